"""The files for the viewers (docs/outputs.md, "Viewers"): each read by a real reader — meshio
for the XDMF frames and the VTK field, LAMMPS read_dump for the text dump — and checked against
the other files of the same run and against the statics the contact network must satisfy."""
import pathlib
import shutil
import subprocess
import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np
import pytest

import rodpull


def text_frames(run):
    return {f.timestep: f for f in run.dumps["withdrawal"]}


def test_text_dump_has_rotation_and_twenty_frames(tiny_run):
    frames = tiny_run.dumps["withdrawal"]
    cols = list(frames[0].atoms.columns)
    assert cols[-6:] == ["omegax", "omegay", "omegaz", "tqx", "tqy", "tqz"]
    # The bed, then output.dump_every (set in conftest) apart, then the last.
    assert len(frames) >= 3
    # Angular velocity as in final.h5 (to the dump's 7 digits), by id.
    last = frames[-1].atoms.set_index("id").sort_index()
    fin = tiny_run.final.particles.assign(id=lambda d: d["id"] + 1).set_index("id").sort_index()
    assert frames[-1].timestep == tiny_run.final.step
    np.testing.assert_allclose(last[["omegax", "omegay", "omegaz"]].to_numpy(), fin[["wx", "wy", "wz"]].to_numpy(),
                               rtol=1e-6, atol=1e-30)


def test_xdmf_frames_read_by_meshio_match_the_text_dump(tiny_run):
    dumps = tiny_run.path / "dumps"
    by_step = text_frames(tiny_run)
    files = sorted((dumps / "frames").glob("step-*.xdmf"))
    assert len(files) == len(by_step)
    for xdmf in files:
        step = int(xdmf.stem[5:])
        mesh = meshio.read(xdmf)
        text = by_step[step].atoms
        order = np.argsort(mesh.point_data["id"])
        t = text.sort_values("id")
        np.testing.assert_array_equal(mesh.point_data["id"][order], t["id"].to_numpy())
        np.testing.assert_allclose(mesh.points[order], t[["x", "y", "z"]].to_numpy(), rtol=1e-11, atol=1e-16)
        np.testing.assert_allclose(mesh.point_data["radius"][order], t["radius"], rtol=1e-8)
        np.testing.assert_allclose(mesh.point_data["angular_velocity"][order], t[["omegax", "omegay", "omegaz"]],
                                   rtol=1e-6, atol=1e-30)
        # The pressure is minus a third of the stress tensor's trace, and the text dump's value.
        sigma = mesh.point_data["stress"].reshape(-1, 3, 3)
        p = mesh.point_data["pressure"]
        np.testing.assert_allclose(p, -np.trace(sigma, axis1=1, axis2=2) / 3, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(p[order], t["pressure"], rtol=1e-6, atol=1e-9)
        assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == len(t)


def test_temporal_collection_lists_every_frame_at_its_withdrawal_time(tiny_run):
    root = ET.parse(tiny_run.path / "dumps" / "withdrawal.xdmf").getroot()
    collection = root.find("Domain/Grid")
    assert collection.get("CollectionType") == "Temporal"
    grids = collection.findall("Grid")
    by_step = text_frames(tiny_run)
    assert len(grids) == len(by_step)
    ts = tiny_run.timeseries.set_index("step")
    for grid, step in zip(grids, sorted(by_step)):
        # Each grid's time is the timeseries' time_s of its step (the withdrawal's clock).
        assert float(grid.find("Time").get("Value")) == pytest.approx(ts.loc[step, "time_s"], rel=1e-9, abs=1e-15)
        for item in grid.iter("DataItem"):
            name, path = item.text.split(":")
            with h5py.File(tiny_run.path / "dumps" / name, "r") as h:
                dims = tuple(int(d) for d in item.get("Dimensions").split())
                assert h[path].size == int(np.prod(dims)), (name, path)


def test_field_vtk_read_by_meshio_is_fields_h5(tiny_run):
    mesh = meshio.read(tiny_run.path / "fields.vtk")
    f = tiny_run.fields
    nz, nr = len(f.z), len(f.r)
    assert mesh.points.shape == (nz * nr, 3)
    # x runs fastest over r', y upwards over -depth.
    np.testing.assert_allclose(mesh.points[:nr, 0], f.r)
    np.testing.assert_allclose(mesh.points[::nr, 1], -f.z[::-1])
    for name in ("R_jam", "P_steady_Pa", "R_jam_excess"):
        grid = mesh.point_data[name].reshape(nz, nr)[::-1]  # back to [depth][radius]
        np.testing.assert_array_equal(np.isnan(grid), np.isnan(f[name]))
        ok = np.isfinite(grid)
        np.testing.assert_array_equal(grid[ok], f[name][ok])


def test_contact_network_balances_each_grain(tiny_run):
    # For a grain touching neither wall: the sum of its contact forces plus its weight is the
    # total force the text dump gives (Newton's third law applied to the pairs as dumped).
    g = tiny_run.scenario["material"]["gravity_m_s2"]
    radius_c = tiny_run.scenario["container"]["diameter_m"] / 2
    files = sorted((tiny_run.path / "dumps" / "contacts").glob("step-*.dump"))
    by_step = text_frames(tiny_run)
    assert len(files) == len(by_step)
    masses = tiny_run.bed.particles.assign(id=lambda d: d["id"] + 1).set_index("id")["mass"]
    for path in (files[0], files[-1]):
        step = int(path.stem[5:])
        c = read_local_dump(path)
        # The package's reader gives the same table.
        mine = tiny_run.contacts[step]
        assert list(mine.columns) == c.names
        np.testing.assert_array_equal(mine.to_numpy(dtype=float), c.data)
        atoms = by_step[step].atoms.set_index("id")
        # Normal part along the line of centres, tangential part across it.
        x1 = atoms.loc[c["id1"], ["x", "y", "z"]].to_numpy()
        x2 = atoms.loc[c["id2"], ["x", "y", "z"]].to_numpy()
        n = (x1 - x2) / np.linalg.norm(x1 - x2, axis=1)[:, None]
        fn, ft = c[:, ["fnx", "fny", "fnz"]], c[:, ["ftx", "fty", "ftz"]]
        assert np.allclose(np.cross(fn, n), 0, atol=1e-9 * np.abs(fn).max())
        assert np.abs((ft * n).sum(axis=1)).max() <= 1e-6 * np.abs(c[:, ["fx", "fy", "fz"]]).max()
        f = c[:, ["fx", "fy", "fz"]]
        np.testing.assert_allclose(fn + ft, f, rtol=0, atol=1e-8 * np.abs(f).max())
        total = {i: np.zeros(3) for i in atoms.index}
        for (i, j), f in zip(c[:, ["id1", "id2"]].astype(int), c[:, ["fx", "fy", "fz"]]):
            total[i] += f
            total[j] -= f
        free = atoms[(atoms["type"] == 1) & (np.hypot(atoms["x"], atoms["y"]) + atoms["radius"] < radius_c * (1 - 1e-9))
                     & (atoms["z"] > atoms["radius"] * (1 + 1e-9))]
        assert len(free) > 100
        scale = np.abs(atoms.loc[free.index, ["fx", "fy", "fz"]].to_numpy()).max() + masses.max() * g
        for i, a in free.iterrows():
            expect = total[i] + np.array([0.0, 0.0, -masses[i] * g])
            np.testing.assert_allclose(expect, a[["fx", "fy", "fz"]].to_numpy(dtype=float), rtol=0, atol=1e-5 * scale)


class read_local_dump:
    """A LAMMPS `dump local` frame as named columns (read here independently of the package)."""

    def __init__(self, path):
        lines = pathlib.Path(path).read_text().splitlines()
        assert lines[0] == "ITEM: TIMESTEP" and lines[2] == "ITEM: NUMBER OF ENTRIES"
        n = int(lines[3])
        self.names = lines[8].split()[2:]
        self.data = np.loadtxt(lines[9:9 + n], ndmin=2)
        assert self.data.shape == (n, len(self.names))

    def __getitem__(self, key):
        if isinstance(key, str):
            return self.data[:, self.names.index(key)].astype(int) if key.startswith("id") else \
                self.data[:, self.names.index(key)]
        rows, cols = key
        return self.data[rows][:, [self.names.index(c) for c in cols]]


def test_lammps_read_dump_reads_the_text_dump(tiny_run, tmp_path):
    lmp = shutil.which("lmp")
    assert lmp, "LAMMPS (lmp) is installed by scripts/install-deps.sh; the peer check needs it"
    frames = tiny_run.dumps["withdrawal"]
    last = frames[-1]
    (tmp_path / "in.read").write_text(
        "units si\natom_style sphere\nboundary f f f\n"
        f"region box block {last.box[0][0]} {last.box[0][1]} {last.box[1][0]} {last.box[1][1]} 0 {last.box[2][1]}\n"
        "create_box 2 box\n"
        f"read_dump {tiny_run.path / 'dumps' / 'withdrawal.dump'} {last.timestep} x y z vx vy vz box yes add keep\n"
        "write_dump all custom out.dump id type x y z vx vy vz modify sort id format float %.17g\n")
    p = subprocess.run([lmp, "-in", "in.read", "-log", "none"], cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    back = rodpull.read_dump(tmp_path / "out.dump")[0].atoms.set_index("id").sort_index()
    mine = last.atoms.set_index("id").sort_index()
    assert len(back) == len(mine)
    np.testing.assert_array_equal(back["type"], mine["type"])
    np.testing.assert_allclose(back[["x", "y", "z", "vx", "vy", "vz"]], mine[["x", "y", "z", "vx", "vy", "vz"]], rtol=1e-15)
