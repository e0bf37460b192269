"""The package against independent readings of the same files (csv, json and h5py directly,
and the physics the files must satisfy), not against its own earlier output."""
import csv
import json
import math
import os
import re
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest

import rodpull


def test_timeseries_is_the_csv_with_its_units(tiny_run):
    with open(tiny_run.path / "timeseries.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    ts = tiny_run.timeseries
    assert len(ts) == len(rows) > 10
    for col in rows[0]:
        np.testing.assert_array_equal(ts[col].to_numpy(dtype=float), [float(r[col]) for r in rows])
    units = ts.attrs["units"]
    assert units["force_N"] == "N" and units["time_s"] == "s" and units["rod_displacement_m"] == "m"
    assert units["force_rho_g_d3"] == "rho g d^3" and units["rod_contacts"] == "1"


def test_steady_force_is_the_mean_over_the_steady_window(tiny_run):
    # result.json's <F> recomputed from the timeseries with the window result.json states.
    res, ts = tiny_run.result, tiny_run.timeseries
    inside = (ts["time_s"] >= res["steady_start_s"] - 1e-12) & (ts["time_s"] <= res["steady_end_s"] + 1e-12)
    assert inside.sum() >= 3
    assert ts.loc[inside, "force_N"].mean() == pytest.approx(res["force_mean_N"], rel=1e-9)
    # The dimensionless column is F / (rho g d^3), d = 1 mm, as docs/outputs.md defines it.
    rho, g = tiny_run.scenario["material"]["density_kg_m3"], tiny_run.scenario["material"]["gravity_m_s2"]
    np.testing.assert_allclose(ts["force_rho_g_d3"], ts["force_N"] / (rho * g * 1e-9), rtol=1e-6, atol=1e-9)


def test_scenario_result_and_info_are_the_files(tiny_run):
    assert tiny_run.result == json.loads((tiny_run.path / "result.json").read_text())
    assert tiny_run.scenario["container"]["diameter_m"] == 0.012
    assert tiny_run.info["status"] == "complete"
    assert tiny_run.value("no_such_key") != tiny_run.value("no_such_key")  # NaN


def test_fields_on_their_grid_satisfy_eq4(tiny_run):
    f = tiny_run.fields
    z, r, rjam = f.grid("R_jam")
    with h5py.File(tiny_run.path / "fields.h5", "r") as h:
        np.testing.assert_array_equal(h["R_jam"][()], rjam)
        np.testing.assert_array_equal(h["radius_m"][()], r)
        assert f.units["P_steady_Pa"] == h["P_steady_Pa"].attrs["unit"].decode() == "Pa"
    # Eq. (4): R_jam = <P(r', z)> / <P_hydro(z)> - 1, wherever both are measured.
    expect = f["P_steady_Pa"] / f["P_hydro_Pa"][:, None] - 1.0
    ok = np.isfinite(expect) & np.isfinite(rjam)
    assert ok.sum() > 0
    np.testing.assert_allclose(rjam[ok], expect[ok], rtol=1e-9, atol=1e-12)
    assert np.all(np.diff(z) > 0) and np.all(np.diff(r) > 0)


def test_bed_particles_match_the_scenario_and_the_dump(tiny_run):
    bed = tiny_run.bed
    p = bed.particles
    assert len(p) == tiny_run.info["particles"] == len(tiny_run.final)
    assert set(p["species"].unique()) == {0, 1}
    assert p["id"].is_unique
    # Grain diameters within the scenario's polydispersity around grains.diameter_m.
    d, w = tiny_run.scenario["grains"]["diameter_m"], tiny_run.scenario["grains"]["polydispersity"]
    dg = 2 * bed.grains["radius"]
    assert dg.min() >= d * (1 - w) * (1 - 1e-12) and dg.max() <= d * (1 + w) * (1 + 1e-12)
    # Grain mass = density x sphere volume.
    rho = tiny_run.scenario["material"]["density_kg_m3"]
    np.testing.assert_allclose(bed.grains["mass"], rho * 4 / 3 * math.pi * bed.grains["radius"] ** 3, rtol=1e-12)
    # Inside the container.
    assert (np.hypot(bed.grains["x"], bed.grains["y"]) <= 0.006).all()
    # The first dump frame is the bed's state: same positions, by id, to the dump's 13 digits.
    frame = tiny_run.dumps["withdrawal"][0]
    assert frame.timestep == bed.step
    a = frame.atoms.set_index("id").sort_index()
    b = p.set_index("id").sort_index()
    np.testing.assert_allclose(a[["x", "y", "z"]].to_numpy(), b[["x", "y", "z"]].to_numpy(), rtol=0, atol=1e-14)
    assert "pair_shear" in bed.internals and "position" not in bed.internals
    assert tiny_run.final.step > bed.step


def test_dump_frames_count_and_truncation(tiny_run, tmp_path):
    frames = tiny_run.dumps["withdrawal"]
    steps = [f.timestep for f in frames]
    assert steps == sorted(steps) and len(steps) >= 3  # first, every output.dump_every, last
    assert frames[0].box.shape == (3, 2)
    text = (tiny_run.path / "dumps" / "withdrawal.dump").read_text().splitlines()
    (tmp_path / "cut.dump").write_text("\n".join(text[:-5]) + "\n")
    with pytest.raises(ValueError, match="declares"):
        rodpull.read_dump(tmp_path / "cut.dump")


def test_sweep_summary_is_each_runs_result(tiny_sweep):
    s = tiny_sweep
    assert s.axes == ["preparation.mu_prep"]
    assert list(s.summary["run"]) == ["run-000", "run-001"]
    assert (s.summary["status"] == "finished").all()
    for _, row in s.summary.iterrows():
        res = s.runs[row["run"]].result
        assert row["force_mean_N"] == pytest.approx(res["force_mean_N"], rel=1e-12)
        assert row["phi_core"] == pytest.approx(res["phi_core"], rel=1e-12)
    assert s.scenario("run-001")["preparation"]["mu_prep"] == 1
    # A lower preparation friction packs denser (the paper's protocol, docs/physics.md).
    phi = dict(zip(s.summary["preparation.mu_prep"], s.summary["phi_core"]))
    assert phi[0.05] > phi[1.0]


def test_errors_name_the_problem(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a rodpull run directory"):
        rodpull.load_run(tmp_path)
    with pytest.raises(FileNotFoundError, match="sweep.json"):
        rodpull.load_sweep(tmp_path)
    with pytest.raises(rodpull.RodpullError, match="withdrawal.sped_m_s"):
        rodpull.run(tmp_path / "bad", set={"withdrawal.sped_m_s": 1.0})
    assert not (tmp_path / "bad" / "result.json").exists()


@pytest.mark.parametrize("column, unit", [
    ("force_N", "N"), ("time_s", "s"), ("withdrawal.speed_m_s", "m/s"), ("material.density_kg_m3", "kg/m^3"),
    ("P_hydro_Pa", "Pa"), ("kinetic_energy_J", "J"), ("force_rho_g_d3", "rho g d^3"), ("phi_core", "1"),
    ("rod_contacts", "1"), ("withdrawal.force_rate_N_s", "N/s"), ("jam_radius_m", "m"),
])
def test_unit_of(column, unit):
    assert rodpull.unit_of(column) == unit


def test_docs_example_runs(tiny_run, tmp_path):
    # The worked example of docs/python.md, run as written on the tiny run.
    import pathlib
    doc = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md").read_text()
    block = re.search(r"```python\n(.*?)```", doc, re.S).group(1)
    code = block.replace("runs/default-20261224-101500", str(tiny_run.path)).replace("fig3.png", str(tmp_path / "f.png"))
    pkg = str(pathlib.Path(rodpull.__file__).resolve().parents[1])
    p = subprocess.run([sys.executable, "-c", f"import sys; sys.path.insert(0, {pkg!r})\n" + textwrap.dedent(code)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "f.png").stat().st_size > 10000


STAMP = re.compile(r"^\[(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)\] (.*)$")


def test_run_log_has_banner_phases_and_summary(tiny_run):
    lines = (tiny_run.path / "rodpull.log").read_text().splitlines()
    parsed = [STAMP.match(line) for line in lines]
    assert all(parsed), [line for line, m in zip(lines, parsed) if not m]
    stamps = [m.group(1) for m in parsed]
    assert stamps == sorted(stamps)
    banner = parsed[0].group(2)
    info = tiny_run.info
    assert banner.startswith(f"rodpull {info['version']} (commit {info['git_commit']}")
    assert " run --out " in banner and "--threads 1" in banner and "| threads 1 |" in banner and "| host " in banner
    text = [m.group(2) for m in parsed]
    prep = next(t for t in text if t.startswith("preparation: "))
    done = next(t for t in text if t.startswith("run finished in "))
    assert any(t.startswith("withdrawal: step ") for t in text)  # progress lines
    assert any(t.startswith("jamming: ") for t in text)
    # The phases' shares: each "name T s (P %)", the percentages adding up to 100 (rounded).
    for line, total_key in ((prep, None), (done, None)):
        shares = [float(p) for p in re.findall(r"\(([\d.]+) %\)", line)]
        assert len(shares) >= 2 and abs(sum(shares) - 100) <= len(shares), line
    # The preparation's total is preparation.json's wall time.
    assert float(re.match(r"preparation: ([\d.]+) s", prep).group(1)) == pytest.approx(
        tiny_run.preparation["wall_s"], abs=0.06)


def test_quiet_keeps_the_summary_and_the_whole_log(tmp_path):
    from conftest import TINY
    # --threads 0: all cores, as simulation.threads = 0 (OpenMP's default: OMP_NUM_THREADS if set).
    args = [rodpull.find_binary(), "run", "--quiet", "--out", str(tmp_path / "q"), "--threads", "0"]
    for k, v in TINY.items():
        args += ["--set", f"{k}={v}"]
    p = subprocess.run(args, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    out = [STAMP.match(line).group(2) for line in p.stdout.splitlines()]
    assert [o.split(":")[0] for o in out] == ["withdrawal", "jamming"], out
    threads = json.loads((tmp_path / "q" / "run.json").read_text())["threads"]
    assert threads == int(os.environ.get("OMP_NUM_THREADS", os.cpu_count())), threads
    log = (tmp_path / "q" / "rodpull.log").read_text()
    assert "preparation: " in log and "run finished in " in log
    both = subprocess.run([rodpull.find_binary(), "run", "-q", "-v", "--out", str(tmp_path / "b")],
                          capture_output=True, text=True)
    assert both.returncode == 1 and "--quiet" in both.stderr and not (tmp_path / "b").exists()


def test_vibration_sweep_shares_one_bed_and_draws_force_against_gamma(tmp_path):
    from conftest import TINY
    import pathlib
    # Issue 29: the container's vibration as a sweep axis, Gamma 0 (the reference) and 3 at 2 kHz
    # (20 periods over the 10 ms withdrawal): both pulls from one bed, the report's figure made.
    lines = ["[sweep]", "threads_per_run = 1", "[set]"]
    lines += [f'"{k}" = {v!r}' for k, v in TINY.items()]
    lines += ['"vibration.frequency_hz" = 2000.0', "[axes]", '"vibration.gamma" = [0.0, 3.0]']
    (tmp_path / "shake.toml").write_text("\n".join(lines) + "\n")
    sweep = rodpull.sweep(tmp_path / "shake.toml", tmp_path / "out", jobs=1)
    rows = sweep.finished.sort_values("vibration_gamma").to_dict("records")
    assert [r["vibration_gamma"] for r in rows] == [0.0, 3.0]
    assert len(list((tmp_path / "out" / "beds").iterdir())) == 1
    assert math.isnan(rows[0]["force_mean_whole_periods_N"]) and rows[1]["vibration_periods_averaged"] >= 1
    # A = Gamma g / (2 pi f)^2.
    assert rows[1]["vibration_amplitude_m"] == pytest.approx(3.0 * 9.8 / (2 * math.pi * 2000.0) ** 2, rel=1e-12)
    subprocess.run(["/usr/bin/python3", str(pathlib.Path(__file__).resolve().parents[1] / "report_sweep.py"), str(tmp_path / "out"),
                    str(tmp_path / "report")], check=True)
    assert (tmp_path / "report" / "fig_vibration.png").stat().st_size > 10000


def test_gas_sweep_shares_one_bed_and_draws_force_against_u_over_umf(tmp_path):
    # Issue 29: the gas's flow as a sweep axis, U/U_mf 0 (the reference) and 0.8: both pulls from
    # one bed, U recorded as 0.8 U_mf, the report's figure made.
    from conftest import TINY
    import pathlib
    lines = ["[sweep]", "threads_per_run = 1", "[set]"]
    lines += [f'"{k}" = {v!r}' for k, v in TINY.items()]
    lines += ["[axes]", '"gas.velocity_over_umf" = [0.0, 0.8]']
    (tmp_path / "gas.toml").write_text("\n".join(lines) + "\n")
    sweep = rodpull.sweep(tmp_path / "gas.toml", tmp_path / "out", jobs=1)
    rows = sweep.finished.sort_values("gas_velocity_over_umf").to_dict("records")
    assert [r["gas_velocity_over_umf"] for r in rows] == pytest.approx([0.0, 0.8], rel=1e-12)
    assert rows[1]["gas_superficial_velocity_m_s"] == pytest.approx(0.8 * rows[1]["gas_U_mf_m_s"], rel=1e-12)
    assert len(list((tmp_path / "out" / "beds").iterdir())) == 1
    assert rows[0]["force_mean_N"] != rows[1]["force_mean_N"]
    subprocess.run(["/usr/bin/python3", str(pathlib.Path(__file__).resolve().parents[1] / "report_sweep.py"),
                    str(tmp_path / "out"), str(tmp_path / "report")], check=True)
    assert (tmp_path / "report" / "fig_gas.png").stat().st_size > 10000
