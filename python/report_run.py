#!/usr/bin/python3
"""Draw the figures of one rodpull run directory: the paper's Fig. 3 analogue, Fig. 7a, Fig. 7b
and a map of the time-averaged pressure around the rod.

Usage: /usr/bin/python3 python/report_run.py RUNDIR OUTDIR

Reads only RUNDIR/timeseries.csv, RUNDIR/result.json and RUNDIR/fields.h5 (docs/outputs.md
documents them). Writes fig3_run, fig7a_hydro, fig7b_rjam and pressure_map as PNG and PDF, and
OUTDIR/index.html. Every number is computed by rodpull; this script only draws.
"""
import html
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rodpull  # noqa: E402
from report_common import save_figure  # noqa: E402

MM = 1e3  # metres to millimetres for the axes
MN = 1e3  # newtons to millinewtons


def number(result, key):
    v = result.get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def fmt(v, spec=".3g"):
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def main(run, out):
    run, out = pathlib.Path(run), pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    loaded = rodpull.load_run(run)
    ts = {c: loaded.timeseries[c].to_numpy() for c in loaded.timeseries.columns}
    res = loaded.result
    h5 = loaded.fields
    if res is None or h5 is None:
        sys.exit(f"report_run: {run} has no result.json or fields.h5 (a run directory of rodpull run/pull)")
    written = []

    def save(fig, name, title):
        save_figure(fig, out, name, title, written)

    t = ts["time_s"]
    t0, t1 = number(res, "steady_start_s"), number(res, "steady_end_s")
    f_mean, f_std = number(res, "force_mean_N"), number(res, "force_std_N")
    f_end, s_end = number(res, "F_end_N"), number(res, "sigma_end_N")
    w_end = number(res, "F_end_window_s")

    # --- Fig. 3 analogue: displacement, force and the normal loads against time ---------------
    fig, axes = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True)
    ax = axes[0]
    ax.plot(t, ts["rod_displacement_m"] * MM, color="k", lw=1)
    ax.set_ylabel(r"rod displacement $\delta z$ [mm]")
    ax = axes[1]
    ax.plot(t, ts["force_N"] * MN, color="C0", lw=0.8, label=r"$F(t)$")
    ax.axvspan(t0, t1, color="C2", alpha=0.15, label="steady window")
    ax.axhline(f_mean * MN, color="C2", lw=1.5,
               label=rf"$\langle F\rangle$ = {fmt(f_mean * MN)} $\pm$ {fmt(f_std * MN, '.2g')} mN")
    if math.isfinite(w_end):
        te = t[-1] - w_end
        ax.fill_between([te, t[-1]], (f_end - 3 * s_end) * MN, (f_end + 3 * s_end) * MN, color="C3", alpha=0.25,
                        label=rf"$F_\mathrm{{end}} \pm 3\sigma_\mathrm{{end}}$ (last {fmt(w_end, '.2g')} s)")
        ax.plot([te, t[-1]], [f_end * MN, f_end * MN], color="C3", lw=1)
    if "commanded_force_N" in ts and np.any(ts["commanded_force_N"] != 0):
        ax.plot(t, ts["commanded_force_N"] * MN, color="0.5", ls="--", lw=1, label=r"command $R\,t$")
    ax.set_ylabel("withdrawal force $F$ [mN]")
    ax.legend(fontsize=7, loc="best")
    ax = axes[2]
    ax.plot(t, ts["normal_force_N"] * MN, color="C1", lw=0.8, label=r"$N_\mathrm{direct} = \sum |F_n|$")
    if "N_jam_N" in ts:
        ax.plot(t, ts["N_jam_N"] * MN, color="C4", lw=0.8,
                label=r"$N_\mathrm{jam} = \int P_\mathrm{rod}\,\pi D\,dh'$")
    ax.axhline(number(res, "N_hydro_N") * MN, color="0.4", ls=":", lw=1.2, label=r"$N_\mathrm{hydro}$")
    ax.axvspan(t0, t1, color="C2", alpha=0.15)
    ax.set_ylabel("normal load on the rod [mN]")
    ax.set_xlabel("time since the start of the withdrawal [s]")
    ax.legend(fontsize=7, loc="best")
    verdict = res.get("steady_verdict", "n/a")
    basis = res.get("steady_verdict_basis", "n/a")
    # The verdict's basis on the force panel: the t statistic of the window's slope and its change
    # between the first and last thirds, against their limits.
    axes[1].text(0.01, 0.02,
                 f"steady window: {verdict} (decided by {basis}); |t| = {fmt(abs(number(res, 'steady_drift_t')), '.2g')}"
                 f" (limit 3), change first->last third {fmt(100 * number(res, 'steady_relative_change'), '.2g')} %"
                 f" (limit {fmt(100 * number(res, 'steady_relative_limit'), '.2g')} %)",
                 transform=axes[1].transAxes, fontsize=6.5, va="bottom",
                 color="C2" if verdict == "stationary" else "C3")
    save(fig, "fig3_run", rf"Fig. 3 analogue: $\delta z(t)$ and $F(t)$; steady window {verdict}, "
         rf"$\mu_\mathrm{{jam}}$ = {fmt(number(res, 'mu_jam'))} (contact point) / "
         rf"{fmt(number(res, 'mu_jam_lammps'))} (LAMMPS split), $\mu_\mathrm{{direct}}$ = {fmt(number(res, 'mu_direct'))}")

    depth = h5["depth_m"][()]
    radius = h5["radius_m"][()]
    origin = h5.attrs["radial_origin"]
    origin = origin.decode() if isinstance(origin, bytes) else str(origin)
    r_label = r"$r'$ from the rod axis [mm]" if origin == "axis" else r"$r'$ from the rod surface [mm]"
    hz = float(h5.attrs["depth_halfwidth_m"])
    hr = float(h5.attrs["radial_halfwidth_m"])
    rod_d = float(h5.attrs["rod_diameter_m"])
    buried = float(h5.attrs["buried_depth_m"])
    rho, g = 2500.0, 9.8
    try:
        import tomllib  # Python 3.11+
        sc = tomllib.loads((run / "scenario.toml").read_text())
        rho, g = sc["material"]["density_kg_m3"], sc["material"]["gravity_m_s2"]
    except Exception:  # scenario.toml unreadable: the paper's values label the reference line
        pass

    # --- Fig. 7a: static pressure profile ---------------------------------------------------
    p_hydro = h5["P_hydro_Pa"][()]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(depth * MM, p_hydro, "o-", ms=3, color="C0",
            label=rf"$\langle P_\mathrm{{hydro}}(z)\rangle$, grains in $z \pm$ {hz * MM:g} mm")
    zz = np.linspace(0, depth.max(), 50)
    ax.plot(zz * MM, rho * g * zz, "--", color="0.5", lw=1, label=r"$\rho g z$")
    rod_edges = h5["rod_depth_edges_m"][()]
    rod_static = h5["rod_P_static_Pa"][()]
    rc = 0.5 * (rod_edges[:, 0] + rod_edges[:, 1])
    ax.plot(rc * MM, rod_static, "s", ms=3, color="C3", label=r"rod spheres, $P_\mathrm{rod}(h')$")
    ax.axvline(buried * MM, color="0.7", lw=0.8, ls=":")
    ax.text(buried * MM, ax.get_ylim()[1] * 0.97, " rod tip", fontsize=7, va="top", color="0.4")
    ax.set_xlabel("depth below the free surface $z$ [mm]")
    ax.set_ylabel("pressure $P$ [Pa]")
    ax.legend(fontsize=8)
    save(fig, "fig7a_hydro", "Fig. 7a: pressure of the static bed before pulling")

    # --- Fig. 7b: R_jam against r' at several depths ----------------------------------------
    r_jam = h5["R_jam"][()]
    status = h5["jam_crossing_status"][()]
    crossing = h5["jam_crossing_m"][()]
    used = [k for k in range(len(depth)) if status[k] != 3]
    if not used:
        used = list(range(len(depth)))
    pick = sorted(set(used[int(round(i))] for i in np.linspace(0, len(used) - 1, min(5, len(used)))))
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(pick)))
    for k, c in zip(pick, colours):
        ax.plot(radius * MM, r_jam[k], "o-", ms=3, color=c, label=f"z = {depth[k] * MM:.3g} mm")
        if math.isfinite(crossing[k]):
            ax.plot([crossing[k] * MM], [0], "x", color=c, ms=8, mew=2)
    # The static bed's own ratio (stress locked in by the pouring), averaged over the same depths.
    if "R_jam_static" in h5:
        r_static = h5["R_jam_static"][()]
        ax.plot(radius * MM, np.nanmean(r_static[used], axis=0), "--", color="0.4", lw=1.2,
                label="static bed (mean over depths)")
        ax.plot(radius * MM, np.nanmean(h5["R_jam_excess"][()][used], axis=0), "-", color="C3", lw=1.5,
                label=r"pull-induced excess $R_\mathrm{jam} - R_\mathrm{static}$")
    ax.axhline(0, color="k", lw=0.8)
    status_text = res.get("jam_radius_status", "")
    jr, js = number(res, "jam_radius_m"), number(res, "jam_radius_stderr_m")
    if not math.isfinite(js):
        js = 0.0
    if math.isfinite(jr):
        ax.axvspan((jr - js) * MM, (jr + js) * MM, color="C3", alpha=0.15)
        ax.axvline(jr * MM, color="C3", lw=1.2, label=f"jammed radius {jr * MM:.3g} $\\pm$ {js * MM:.2g} mm (s.e.)")
    elif status_text == "lower_bound":
        lb = number(res, "jam_radius_lower_bound_m")
        ax.axvline(lb * MM, color="C3", lw=1.2, ls="--", label=f"jammed radius > {lb * MM:.3g} mm (censored depths)")
    elif status_text:
        ax.text(0.98, 0.98, f"no headline radius: {status_text}", transform=ax.transAxes, ha="right", va="top",
                fontsize=8, color="C3")
    if origin == "axis":
        ax.axvspan(0, 0.5 * rod_d * MM, color="0.8", label="rod")
    ax.set_xlabel(r_label)
    ax.set_ylabel(r"$R_\mathrm{jam} = \langle P\rangle/\langle P_\mathrm{hydro}\rangle - 1$")
    ax.legend(fontsize=7, loc="best")
    found = res.get("jam_depths_found", 0)
    save(fig, "fig7b_rjam", rf"Fig. 7b: $R_\mathrm{{jam}}(r')$ (windows $r' \pm$ {hr * MM:g} mm, $z \pm$ {hz * MM:g} mm);"
         f" crossing at {found} depths")

    # --- Map of <P(r', z)> and of R_jam -------------------------------------------------------
    p_steady = h5["P_steady_Pa"][()]

    def cell_edges(c):
        step = c[1] - c[0] if len(c) > 1 else 1e-3
        return np.concatenate([[c[0] - step / 2], c + step / 2])

    re_, ze = cell_edges(radius) * MM, cell_edges(depth) * MM
    fig, axes = plt.subplots(1, 2, figsize=(10, 5), sharey=True)
    m0 = axes[0].pcolormesh(re_, ze, np.ma.masked_invalid(p_steady), cmap="magma", shading="flat")
    fig.colorbar(m0, ax=axes[0], label=r"$\langle P(r', z)\rangle$ [Pa]")
    lim = np.nanmax(np.abs(r_jam)) if np.any(np.isfinite(r_jam)) else 1.0
    lim = min(lim, 3.0)
    m1 = axes[1].pcolormesh(re_, ze, np.ma.masked_invalid(r_jam), cmap="RdBu_r", vmin=-lim, vmax=lim, shading="flat")
    fig.colorbar(m1, ax=axes[1], label=r"$R_\mathrm{jam}$")
    ok = np.isfinite(crossing)
    for ax in axes:
        if origin == "axis":
            ax.fill_between([0, 0.5 * rod_d * MM], 0, buried * MM, color="0.6")
        ax.plot(crossing[ok] * MM, depth[ok] * MM, "wo", mec="k", ms=4, label="R_jam = 0")
        ax.set_xlabel(r_label)
        ax.set_xlim(0 if origin == "axis" else re_[0], re_[-1])
        ax.set_ylim(ze[-1], ze[0])
    axes[0].set_ylabel("depth below the free surface $z$ [mm]")
    axes[1].legend(fontsize=7, loc="lower right")
    fa = res.get("fields_frames_averaged", 0)
    save(fig, "pressure_map", rf"Pressure around the rod over the steady window ({fa} frames)")

    keys = ["n_grains", "phi_global", "phi_core", "force_mean_N", "force_std_N", "N_hydro_N", "mu_hydro",
            "N_jam_N", "N_direct_N", "mu_jam", "mu_jam_contact_point", "mu_jam_lammps", "mu_direct", "N_jam_static_N",
            "measured_depth_m", "jam_radius_status", "jam_radius_m", "jam_radius_stderr_m", "jam_radius_lower_bound_m",
            "n_jam", "jam_depths_found", "jam_excess_radius_status", "jam_excess_radius_m", "R_jam_next_to_rod",
            "R_jam_static_next_to_rod", "R_jam_excess_next_to_rod", "steady_verdict", "steady_verdict_basis",
            "steady_drift_t", "steady_relative_change"]
    table = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(str(res.get(k)))}</td></tr>" for k in keys)
    items = "\n".join(
        f'<h2>{html.escape(name)}</h2><p><img src="{name}.png" width="700"> <a href="{name}.pdf">PDF</a></p>'
        for name, _ in written)
    (out / "index.html").write_text(
        "<!doctype html><html><head><meta charset='utf-8'><title>rodpull run report</title></head><body>"
        f"<h1>rodpull run {html.escape(str(run))}</h1><table>{table}</table>{items}</body></html>\n")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: report_run.py RUNDIR OUTDIR")
    main(sys.argv[1], sys.argv[2])
