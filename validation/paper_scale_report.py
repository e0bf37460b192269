#!/usr/bin/python3
"""Figures and the claim-by-claim comparison of the paper-scale study.

    paper_scale_report.py [RESULTS_DIR] [OUT_DIR] [--docs=docs/validation.md]

RESULTS_DIR (default validation/results/paper_scale) holds one folder per finished piece of
validation/paper_scale.sh (result.json, preparation.json, rjam.csv, crossings.csv, ...). Writes to
OUT_DIR (default RESULTS_DIR):
- summary.csv: one row per piece with the quantities of Figs. 6 and 7;
- fig6_force_njam_mu.png: <F>, N_jam (both lever arms) with N_hydro, and mu_jam against phi_core;
- fig7a_hydro.png, fig7b_rjam.png, fig7c_radius.png, pressure_map.png (the reference piece);
- claims.md: each of the paper's DEM claims, reproduced or not, with the numbers and the rule
  that decided it (the rules are in this file, stated beside each claim);
- pieces.md: every piece and its cost; shortcuts.md: each shortcut against the reference;
- the same figures and claims.md with the suffix _5d for the paper-length pulls (long5d_*: 5 d
  of travel), and paper_length.md: each beside the 0.6 d piece of its bed.
With --docs=FILE the three tables also replace their marked blocks in FILE.
Derived files: they are replaced on every call (the results they come from never are).
"""
import csv
import json
import math
import re
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
import rodpull  # noqa: E402

MM, MN = 1e3, 1e3
# The paper's Fig. 7a/7b point (Dg/D = 1.422, phi = 0.621) and its crossing r' ~ 11 d.
PAPER_PHI, PAPER_CROSSING_M = 0.621, 11e-3


def num(d, k):
    v = d.get(k)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def read_csv(path):
    """A piece's table; its compressed copy (name.gz, as validation/extract_fields.py writes the
    large ones) when there is one."""
    path = pathlib.Path(path)
    if not path.exists() and path.with_name(path.name + ".gz").exists():
        path = path.with_name(path.name + ".gz")
    table = rodpull.read_table(path)
    return {k: table[k].to_numpy(dtype=float) for k in table.columns} if len(table) else {}


def depth_corrected_drift(ts, res, scenario):
    """The steady window's relative change with F scaled to the depth at the window's start:
    F (h_1 / h)^2 with h = h0 - dz. Both the hydrostatic friction and the paper's jammed-zone
    law make F grow as h^2, so over a long pull F falls with the depth it loses (5 d of 35 d:
    -26 %) even in a steady state; this is the change that is left. Returns the mean of the
    first and last thirds' difference over the window's mean (like steady_relative_change)."""
    if not ts or "rod_displacement_m" not in ts:
        return {"drift_depth_corrected": math.nan}
    h0 = scenario.get("rod", {}).get("depth_m", 0.035)
    t0 = num(res, "steady_start_s")
    w = ts["time_s"] >= t0 - 1e-12
    h = h0 - ts["rod_displacement_m"][w]
    if w.sum() < 6 or np.any(h <= 0):
        return {"drift_depth_corrected": math.nan}
    fc = ts["force_N"][w] * (h[0] / h) ** 2
    third = len(fc) // 3
    return {"drift_depth_corrected": float((fc[-third:].mean() - fc[:third].mean()) / fc.mean())}


def dominant_period(ts):
    """The strongest period of F(dz) beyond the first 1 d (the approach to the first peak), from
    the spectrum of the detrended record; nan for records shorter than 2 d."""
    if not ts or "rod_displacement_m" not in ts:
        return math.nan
    z, f = ts["rod_displacement_m"], ts["force_N"]
    if z.max() < 2e-3:
        return math.nan
    zz = np.linspace(1e-3, z.max(), 4096)
    ff = np.interp(zz, z, f)
    ff = ff - np.polyval(np.polyfit(zz, ff, 1), zz)
    amp = np.abs(np.fft.rfft(ff * np.hanning(len(ff))))
    k = np.fft.rfftfreq(len(zz), zz[1] - zz[0])
    return float(1.0 / k[1 + int(np.argmax(amp[1:]))])


def target_from_name(piece):
    """The point a piece stands for (phi<target> in its name), for a bed prepared with preparation
    keys as given (validation/paper_scale.tsv's prep column) rather than by the target search."""
    m = re.search(r"phi(\d\.\d+)", piece)
    return float(m.group(1)) if m else math.nan


def load(results):
    pieces = []
    for d in sorted(p for p in results.iterdir() if (p / "result.json").exists()):
        piece = rodpull.load_run(d)
        res, prep = piece.result, piece.preparation or {}
        run = json.loads((d / "pull_run.json").read_text()) if (d / "pull_run.json").exists() else {}
        prun = json.loads((d / "prepare_run.json").read_text()) if (d / "prepare_run.json").exists() else {}
        ts = read_csv(d / "timeseries.csv")
        n = len(ts.get("time_s", []))
        # <F>'s standard error from block means of the steady window (the samples are correlated).
        err = math.nan
        if n:
            t0 = num(res, "steady_start_s")
            f = ts["force_N"][ts["time_s"] >= t0 - 1e-12]
            blocks = [b.mean() for b in np.array_split(f, 8) if len(b)]
            if len(blocks) > 2:
                err = float(np.std(blocks, ddof=1) / math.sqrt(len(blocks)))
        ratio = num(res, "grain_diameter_m") / num(res, "rod_diameter_m")
        cal = prep.get("calibration", {})
        profiles = {}
        if (d / "rjam.csv").exists() or (d / "rjam.csv.gz").exists():
            rj = read_csv(d / "rjam.csv")
            for key in ("R_jam", "R_jam_excess"):
                _, m, e, c = depth_averaged(rj, key, num(res, "measured_depth_m"))
                profiles[key] = (float(m[0]), float(e[0]), c)
        pieces.append({"piece": d.name, "dir": d, "res": res, "prep": prep, "ratio": round(ratio, 3),
                       "scenario": piece.scenario or {}, "steps": num(run, "steps"), "ts": ts, "run": run,
                       "prep_run": prun,
                       "phi": num(res, "phi_core"), "F": num(res, "force_mean_N"), "F_err": err,
                       "target": num(cal, "target_phi_core") if cal else target_from_name(d.name),
                       "prep_wall_s": num(prun, "wall_s") + num(cal, "calibration_wall_s") if cal else num(prun, "wall_s"),
                       "pull_wall_s": num(run, "withdrawal_wall_s"), "particles": num(run, "particles"),
                       "profiles": profiles, **depth_corrected_drift(ts, res, piece.scenario or {}),
                       "period_m": dominant_period(ts)})
    return pieces


SUMMARY_KEYS = ["phi_core", "phi_global", "n_grains", "pull_speed_m_s", "inertial_number", "measured_depth_m",
                "force_mean_N", "force_std_N", "N_hydro_N", "mu_hydro", "N_jam_contact_point_N", "N_jam_lammps_N",
                "N_direct_N", "mu_jam_contact_point", "mu_jam_lammps", "mu_direct", "N_jam_static_N",
                "steady_verdict", "steady_verdict_basis", "steady_relative_change", "jam_radius_status",
                "jam_radius_m", "jam_radius_stderr_m", "jam_radius_lower_bound_m", "jam_radius_found_mean_m",
                "jam_depths_found", "jam_depths_beyond", "jam_depths_no_excess", "n_jam", "jam_excess_radius_status",
                "jam_excess_radius_m", "jam_excess_radius_found_mean_m", "jam_excess_depths_found",
                "jam_static_radius_status", "jam_static_radius_found_mean_m", "R_jam_next_to_rod",
                "R_jam_static_next_to_rod", "R_jam_excess_next_to_rod"]


def write_summary(pieces, out):
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.writer(f)
        prof = ["R_jam_profile_next_to_rod", "R_jam_profile_stderr", "R_jam_profile_crossing_m",
                "excess_profile_next_to_rod", "excess_profile_stderr", "excess_profile_crossing_m"]
        w.writerow(["piece", "size_ratio", "target_phi_core", "force_stderr_N", "prepare_wall_s", "pull_wall_s",
                    "particles"] + prof + SUMMARY_KEYS)
        for p in pieces:
            pr = [v for key in ("R_jam", "R_jam_excess") for v in p["profiles"].get(key, (math.nan,) * 3)]
            w.writerow([p["piece"], p["ratio"], p["target"], p["F_err"], p["prep_wall_s"], p["pull_wall_s"],
                        p["particles"]] + pr + [p["res"].get(k) for k in SUMMARY_KEYS])


def is_study(p):
    """A packing of the study (r<ratio>_phi<target>_s<replica>), not a shortcut, travel or
    paper-length point."""
    return not p["piece"].startswith(("short_", "travel_", "long5d_"))


def is_paper_length(p):
    """A paper-length pull (long5d_phi<target>_s<replica>: 5 d at 30x and 2 dt) of a study bed."""
    return p["piece"].startswith("long5d_")


def by_ratio(pieces):
    groups = {}
    for p in pieces:
        groups.setdefault(p["ratio"], []).append(p)
    for g in groups.values():
        g.sort(key=lambda p: p["phi"])
    return groups


def slope_with_error(x, y, yerr):
    """Weighted least-squares slope and its standard error (errors scaled by the fit's scatter)."""
    x, y, yerr = map(np.asarray, (x, y, yerr))
    ok = np.isfinite(x) & np.isfinite(y)
    x, y, yerr = x[ok], y[ok], yerr[ok]
    if len(x) < 3:
        return math.nan, math.nan
    have = np.isfinite(yerr) & (yerr > 0)
    weighted = bool(np.all(have))
    # With errors for every point: weights 1/err^2, the error scaled up by the fit's scatter when
    # that is larger; without: an unweighted fit whose error comes from its scatter alone.
    w = 1.0 / np.maximum(yerr, 1e-300) ** 2 if weighted else np.ones_like(y)
    A = np.vstack([np.ones_like(x), x]).T
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    beta = cov @ (A.T @ (w * y))
    chi2 = float(np.sum(w * (y - A @ beta) ** 2)) / max(len(x) - 2, 1)
    return float(beta[1]), float(math.sqrt(cov[1, 1] * (max(chi2, 1.0) if weighted else chi2)))


def reference(pieces):
    """The piece closest to the paper's Fig. 7a/7b point."""
    cands = [p for p in pieces if abs(p["ratio"] - 1.422) < 0.05] or pieces
    return min(cands, key=lambda p: abs(p["phi"] - PAPER_PHI)) if cands else None


def fig6(pieces, out, suffix=""):
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for i, (ratio, g) in enumerate(sorted(by_ratio(pieces).items())):
        c = f"C{i}"
        phi = [p["phi"] for p in g]
        axes[0].errorbar(phi, [p["F"] * MN for p in g], yerr=[p["F_err"] * MN for p in g], fmt="o-", color=c,
                         label=f"$D_g/D$ = {ratio:g}")
        axes[1].plot(phi, [num(p["res"], "N_jam_contact_point_N") * MN for p in g], "o-", color=c,
                     label=f"$N_{{jam}}$ Eq. 3 contact point, {ratio:g}")
        axes[1].plot(phi, [num(p["res"], "N_jam_lammps_N") * MN for p in g], "s--", color=c, mfc="none",
                     label=f"$N_{{jam}}$ LAMMPS half split, {ratio:g}")
        axes[1].plot(phi, [num(p["res"], "N_hydro_N") * MN for p in g], ":", color="r")
        for key, m, ls in (("mu_jam_contact_point", "o", "-"), ("mu_jam_lammps", "s", "--"), ("mu_direct", "^", ":")):
            axes[2].plot(phi, [num(p["res"], key) for p in g], m + ls, color=c, mfc="none" if m != "o" else c,
                         label=f"{key}, {ratio:g}")
    axes[2].axhline(0.2, color="0.5", lw=0.8)
    axes[2].text(axes[2].get_xlim()[0], 0.205, r" $\mu_c$ = 0.2", fontsize=7, color="0.4")
    axes[0].set_ylabel(r"$\langle F\rangle$ [mN]")
    axes[1].set_ylabel(r"$N_{jam}$ [mN] (red dotted: $N_{hydro}$)")
    axes[2].set_ylabel(r"$\mu_{jam} = \langle F\rangle / N_{jam}$, $\mu_{direct}$")
    titles = ["Fig. 6a: mean withdrawal force", "Fig. 6b: normal force on the rod", "Fig. 6c: friction coefficient"]
    for ax, t in zip(axes, titles):
        ax.set_xlabel(r"$\phi_{core}$ of the prepared bed")
        ax.set_title(t, fontsize=9)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / f"fig6_force_njam_mu{suffix}.png", dpi=120)
    plt.close(fig)


def finish(fig, ax, xlabel, ylabel, title, path):
    """Labels, legend, and the figure written to path (PNG) and closed."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig_force_records(pieces, out, suffix=""):
    """F against the rod's displacement for every piece, with each one's steady window (Fig. 3)."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, p in enumerate(sorted(pieces, key=lambda p: (p["ratio"], p["phi"]))):
        ts = read_csv(p["dir"] / "timeseries.csv")
        if not ts:
            continue
        dz, f, t = ts["rod_displacement_m"] * MM, ts["force_N"] * MN, ts["time_s"]
        ax.plot(dz, f, lw=0.6, color=f"C{i}", label=f"{p['piece']} (phi_core {p['phi']:.4f}): "
                f"<F> {p['F'] * MN:.3g} mN, {p['res'].get('steady_verdict')}")
        w = t >= num(p["res"], "steady_start_s") - 1e-12
        ax.plot(dz[w], np.full(w.sum(), p["F"] * MN), "--", color=f"C{i}", lw=1.2)
    finish(fig, ax, r"rod displacement $\delta z$ [d = mm]", "withdrawal force F [mN]",
           "Force records (dashed: <F> over each steady window)", out / f"fig3_force_records{suffix}.png")


def fig_speed_records(pieces, out):
    """The shortcut study's speed points on the reference bed: F against the rod's displacement at
    each pull speed (its inertial number in the label). Quasi-static if the records coincide."""
    speed = [p for p in pieces if p["piece"] == "r1.42_phi0.620_s1" or
             (p["piece"].startswith("short_v") or p["piece"] == "short_dt2_phi0.620")]
    if len(speed) < 2:
        return
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, p in enumerate(sorted(speed, key=lambda q: -num(q["res"], "pull_speed_m_s"))):
        ts = p["ts"]
        if not ts:
            continue
        sim = p["scenario"].get("simulation", {})
        dtf = sim.get("time_step_s", 1.0101525445522107e-06) / 1.0101525445522107e-06
        v = num(p["res"], "pull_speed_m_s") / 9.899494937e-05
        ax.plot(ts["rod_displacement_m"] * MM, ts["force_N"] * MN, lw=0.7, color=f"C{i}",
                label=f"{v:.3g}x the paper's speed, {dtf:.2g} dt (I = {num(p['res'], 'inertial_number'):.2g}): "
                      f"{p['piece']}")
    finish(fig, ax, r"rod displacement $\delta z$ [d = mm]", "withdrawal force F [mN]",
           "Pull speed on one bed (phi_core 0.619, Dg/D 1.422)", out / "fig_speed_records.png")


def hydro_fit(rj, buried):
    """Linear fit of P_hydro(z) over z <= the rod depth, and the slope below it."""
    z = np.unique(rj["depth_m"])
    ph = np.array([rj["P_hydro_Pa"][rj["depth_m"] == v][0] for v in z])
    ok = np.isfinite(ph)
    z, ph = z[ok], ph[ok]
    shallow = (z >= 3e-3) & (z <= buried)
    deep = z > buried + 5e-3
    out = {"z": z, "P": ph}
    if shallow.sum() >= 3:
        a = np.polyfit(z[shallow], ph[shallow], 1)
        pred = np.polyval(a, z[shallow])
        out["slope"], out["intercept"] = a[0], a[1]
        out["r2"] = 1 - np.sum((ph[shallow] - pred) ** 2) / np.sum((ph[shallow] - ph[shallow].mean()) ** 2)
    if deep.sum() >= 3:
        out["deep_slope"] = np.polyfit(z[deep & (z < z.max() - 3e-3)], ph[deep & (z < z.max() - 3e-3)], 1)[0] \
            if (deep & (z < z.max() - 3e-3)).sum() >= 3 else math.nan
    return out


def fig7(ref, pieces, out, suffix=""):
    d = ref["dir"]
    rj = read_csv(d / "rjam.csv")
    res = ref["res"]
    buried = num(res, "measured_depth_m")
    h = hydro_fit(rj, buried)
    rho_g = 2500 * 9.8
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(h["z"] * MM, h["P"] / (rho_g * 1e-3), "o", ms=3, label=r"$\langle P_{hydro}(z)\rangle$, static bed")
    if "slope" in h:
        zz = np.linspace(0, buried, 20)
        ax.plot(zz * MM, (h["slope"] * zz + h["intercept"]) / (rho_g * 1e-3), "-", color="C1",
                label=f"linear fit to the rod depth, $R^2$ = {h['r2']:.4f}")
    ax.axvline(buried * MM, color="0.6", ls=":", lw=1)
    ax.set_xlabel("depth $z$ below the measured free surface [d = mm]")
    ax.set_ylabel(r"$\langle P_{hydro}\rangle / \rho g d$")
    ax.set_title(f"Fig. 7a: {ref['piece']} ($\\phi_{{core}}$ {ref['phi']:.4f})", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"fig7a_hydro{suffix}.png", dpi=120)
    plt.close(fig)

    depths = np.unique(rj["depth_m"])
    used = [z for z in depths if 2e-3 <= z <= buried - 2e-3]
    pick = [used[int(round(i))] for i in np.linspace(0, len(used) - 1, min(5, len(used)))] if used else []
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for z, c in zip(pick, plt.cm.viridis(np.linspace(0, 0.85, len(pick)))):
        m = rj["depth_m"] == z
        axes[0].plot(rj["radius_m"][m] * MM, rj["R_jam"][m], "o-", ms=2.5, color=c, label=f"z = {z * MM:.0f} d")
        axes[1].plot(rj["radius_m"][m] * MM, rj["R_jam_excess"][m], "o-", ms=2.5, color=c, label=f"z = {z * MM:.0f} d")
    for ax, name in zip(axes, ("R_jam (Eq. 4)", "pull-induced excess R_jam - R_static")):
        ax.axhline(0, color="k", lw=0.8)
        ax.axvline(PAPER_CROSSING_M * MM, color="r", ls=":", lw=1, label="paper: crossing at r' = 11 d")
        ax.set_xlabel("r' from the rod axis [d = mm]")
        ax.set_title(name, fontsize=9)
        ax.legend(fontsize=6)
    axes[0].set_ylabel(r"$R_{jam}$")
    status = res.get("jam_radius_status")
    fig.suptitle(f"Fig. 7b: {ref['piece']} ($\\phi_{{core}}$ {ref['phi']:.4f}); radius status: {status}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / f"fig7b_rjam{suffix}.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for i, (ratio, g) in enumerate(sorted(by_ratio(pieces).items())):
        for key, mk, lab in (("jam", "o", "R_jam"), ("jam_excess", "s", "excess")):
            for p in g:
                r = p["res"]
                st = r.get(f"{key}_radius_status")
                if st == "measured":
                    ax.errorbar(p["phi"], num(r, f"{key}_radius_axis_m") * MM,
                                yerr=num(r, f"{key}_radius_stderr_m") * MM, fmt=mk, color=f"C{i}")
                elif st == "lower_bound":
                    lb = num(r, f"{key}_radius_lower_bound_m") * MM
                    ax.annotate("", xy=(p["phi"], lb + 3), xytext=(p["phi"], lb),
                                arrowprops={"arrowstyle": "->", "color": f"C{i}"})
                    ax.plot(p["phi"], lb, mk, color=f"C{i}", mfc="none")
                elif st == "few_depths":
                    ax.plot(p["phi"], num(r, f"{key}_radius_found_mean_m") * MM, mk, color=f"C{i}", mfc="none",
                            alpha=0.5)
        ax.plot([], [], "o", color=f"C{i}", label=f"$D_g/D$ = {ratio:g}: R_jam crossing (s: excess)")
    for i, (ratio, g) in enumerate(sorted(by_ratio(pieces).items())):
        pts = [(p["phi"], p["profiles"]["R_jam_excess"]) for p in g if "R_jam_excess" in p["profiles"]]
        for phi, (m, e, c) in pts:
            ax.plot(phi, c * MM if math.isfinite(c) else 0.0, "D", color=f"C{i}", mfc="none" if not math.isfinite(c)
                    else f"C{i}", ms=7)
        if pts:
            ax.plot([], [], "D", color=f"C{i}", label=f"{ratio:g}: depth-averaged excess crossing (open, at 0: none)")
    ax.plot([PAPER_PHI], [PAPER_CROSSING_M * MM], "r*", ms=12, label="paper, Fig. 7b")
    finish(fig, ax, r"$\phi_{core}$", "jammed radius r' from the axis [d = mm]",
           "Fig. 7c (open: <3 depths, not a headline; arrows: lower bounds)", out / f"fig7c_radius{suffix}.png")

    rad, dep = np.unique(rj["radius_m"]), depths
    grid = rj["R_jam_excess"].reshape(len(dep), len(rad))
    fig, axes = plt.subplots(1, 2, figsize=(11, 5), sharey=True)
    for ax, field, name in ((axes[0], rj["P_steady_Pa"].reshape(len(dep), len(rad)), "<P(r', z)> [Pa]"),
                            (axes[1], grid, "R_jam - R_static")):
        lim = None if field is not grid else min(np.nanmax(np.abs(grid)), 1.0)
        m = ax.pcolormesh(rad * MM, dep * MM, np.ma.masked_invalid(field), shading="nearest",
                          cmap="magma" if lim is None else "RdBu_r",
                          **({} if lim is None else {"vmin": -lim, "vmax": lim}))
        fig.colorbar(m, ax=ax, label=name)
        ax.set_xlabel("r' from the rod axis [mm]")
        ax.set_ylim(dep.max() * MM, 0)
    axes[0].set_ylabel("depth z [mm]")
    fig.suptitle(f"Pressure around the rod over the steady window, {ref['piece']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / f"pressure_map{suffix}.png", dpi=120)
    plt.close(fig)
    return h


def depth_averaged(rj, key, buried, z_min=5e-3, margin=3e-3):
    """R(r') averaged over the depth windows between z_min and the rod tip less a margin, with the
    standard error over those depths, and where it first falls to <= 0 (linear interpolation)."""
    depths = np.unique(rj["depth_m"])
    rad = np.unique(rj["radius_m"])
    use = [z for z in depths if z_min <= z <= buried - margin]
    if not use:
        return rad, np.full(len(rad), np.nan), np.full(len(rad), np.nan), math.nan
    rows = np.array([[rj[key][(rj["depth_m"] == z) & (rj["radius_m"] == r)][0] for r in rad] for z in use])
    mean = np.nanmean(rows, axis=0)
    err = np.nanstd(rows, axis=0, ddof=1) / np.sqrt(np.sum(np.isfinite(rows), axis=0))
    cross = math.nan
    ok = np.isfinite(mean)
    r_ok, m_ok = rad[ok], mean[ok]
    if len(m_ok) and m_ok[0] > 0:
        for k in range(1, len(m_ok)):
            if m_ok[k] <= 0:
                cross = r_ok[k - 1] + (r_ok[k] - r_ok[k - 1]) * m_ok[k - 1] / (m_ok[k - 1] - m_ok[k])
                break
    return rad, mean, err, cross


def verdict(ok, undecided=False):
    return "undecided" if undecided else ("reproduced" if ok else "not reproduced")


def claims(pieces, ref, h, out, suffix=""):
    lines = ["| # | the paper's claim | rule (decides the verdict) | rodpull, numbers | verdict |", "|---|---|---|---|---|"]
    steady = [p for p in pieces if p["res"].get("steady_verdict") == "stationary"]
    lines.append("| 0 | (premise) the force is measured in a steady slipping state | the steady window's verdict is "
                 "`stationary` (t-test and relative change <= 10 %) | " +
                 "; ".join(f"{p['piece']}: {p['res'].get('steady_verdict')} ({p['res'].get('steady_verdict_basis')}, "
                           f"change {100 * num(p['res'], 'steady_relative_change'):.0f} %)" for p in pieces) +
                 f" | {verdict(len(steady) == len(pieces))} |")
    corrected = [p for p in pieces if math.isfinite(p["drift_depth_corrected"])]
    lines.append("| 0b | (premise, with the depth the rod loses) the force is steady once F is scaled by (h_1/h)^2 "
                 "(F grows as h^2) | the relative change of F (h_1/h)^2 between the steady window's first and last "
                 "thirds <= 10 % | " +
                 "; ".join(f"{p['piece']}: {100 * p['drift_depth_corrected']:+.0f} %" for p in corrected) +
                 f" | {verdict(all(abs(p['drift_depth_corrected']) <= 0.1 for p in corrected), not corrected)} |")
    groups = by_ratio(pieces)
    g142 = groups.get(min(groups, key=lambda r: abs(r - 1.422)), []) if pieces else []
    for ratio, g in sorted(groups.items()):
        phi = [p["phi"] for p in g]
        s, e = slope_with_error(phi, [p["F"] for p in g], [p["F_err"] for p in g])
        sj, ej = slope_with_error(phi, [num(p["res"], "N_jam_lammps_N") for p in g], [math.nan] * len(g))
        lines.append(f"| 1 | <F> and N_jam rise with phi (Dg/D {ratio:g}) | slopes d<F>/dphi and dN_jam/dphi (LAMMPS "
                     f"split) > 2 standard errors over >= 3 packings | d<F>/dphi = {s:.3g} +- {e:.3g} N; dN_jam/dphi = "
                     f"{sj:.3g} +- {ej:.3g} N ({len(g)} packings, phi {min(phi, default=math.nan):.4f}-"
                     f"{max(phi, default=math.nan):.4f}) | {verdict(s > 2 * e and sj > 2 * ej, not math.isfinite(s))} |")
    dense = max(g142, key=lambda p: p["phi"]) if g142 else None
    # The lever arm of the paper: the one whose mu_jam lies closer to mu_c = 0.2 (its Fig. 6c).
    mu_cp = np.nanmean([num(p["res"], "mu_jam_contact_point") for p in g142]) if g142 else math.nan
    mu_l = np.nanmean([num(p["res"], "mu_jam_lammps") for p in g142]) if g142 else math.nan
    lammps_arm = abs(mu_l - 0.2) < abs(mu_cp - 0.2)
    arm = "LAMMPS half split" if lammps_arm else "Eq. 3 contact point"
    if dense:
        r_cp = num(dense["res"], "N_jam_contact_point_N") / num(dense["res"], "N_hydro_N")
        r_l = num(dense["res"], "N_jam_lammps_N") / num(dense["res"], "N_hydro_N")
        lines.append(f"| 2 | N_jam >> N_hydro at dense packings | N_jam/N_hydro > 2 at the densest packing, for the "
                     f"lever arm whose mu_jam is closer to mu_c (here: {arm}) | phi {dense['phi']:.4f}: N_jam/N_hydro "
                     f"= {r_cp:.3g} (Eq. 3 contact point), {r_l:.3g} (LAMMPS split) | "
                     f"{verdict((r_l if lammps_arm else r_cp) > 2)} |")
    for ratio, g in sorted(groups.items()):
        for key, name in (("mu_jam_contact_point", "Eq. 3 contact point"), ("mu_jam_lammps", "LAMMPS half split"),
                          ("mu_direct", "F / sum F_n")):
            mus = np.array([num(p["res"], key) for p in g])
            mus = mus[np.isfinite(mus)]
            if len(mus):
                rel = mus.std(ddof=1) / mus.mean() if len(mus) > 1 else math.nan
                lines.append(f"| 3 | mu_jam nearly constant, close to mu_c = 0.2 ({name}, Dg/D {ratio:g}) | spread "
                             f"< 25 % of the mean and mean in [0.1, 0.3] | mean {mus.mean():.3f}, spread "
                             f"{100 * rel:.2g} % ({len(mus)} packings) | "
                             f"{verdict(rel < 0.25 and 0.1 <= mus.mean() <= 0.3, len(mus) < 2)} |")
    if h and "slope" in h:
        ratio = h.get("deep_slope", math.nan) / h["slope"]
        lines.append(f"| 4 | P_hydro(z) linear to 35 d, Janssen saturation deeper | R^2 > 0.99 of the linear fit to the "
                     f"rod depth; slope below it < 0.8 of the slope above | R^2 = {h['r2']:.4f}, slope "
                     f"{h['slope'] / (2500 * 9.8):.3g} rho g; deeper slope ratio {ratio:.2f} | "
                     f"{verdict(h['r2'] > 0.99 and ratio < 0.8, not math.isfinite(ratio))} |")
    if ref:
        r = ref["res"]
        rj = read_csv(ref["dir"] / "rjam.csv")
        buried = num(r, "measured_depth_m")
        _, raw, raw_e, raw_cross = depth_averaged(rj, "R_jam", buried)
        _, exc, exc_e, exc_cross = depth_averaged(rj, "R_jam_excess", buried)
        lines.append(f"| 5a | a high-pressure region next to the rod (phi 0.621): R_jam > 0 there | depth-averaged R "
                     f"(z from 5 d to the tip less 3 d) in the innermost window > 2 standard errors over depths | "
                     f"{ref['piece']} (phi {ref['phi']:.4f}): R_jam {raw[0]:.3g} +- {raw_e[0]:.2g}; pull-induced "
                     f"excess {exc[0]:.3g} +- {exc_e[0]:.2g} | {verdict(raw[0] > 2 * raw_e[0])} (excess: "
                     f"{verdict(exc[0] > 2 * exc_e[0])}) |")
        lines.append(f"| 5c | the zone's edge near r' ~ 11 d (depth-averaged profile) | where the depth-averaged R "
                     f"first falls to 0, within 11 +- 2 d | R_jam: {raw_cross * MM:.3g} d; pull-induced excess: "
                     f"{exc_cross * MM:.3g} d | {verdict(abs(raw_cross - PAPER_CROSSING_M) <= 2e-3)} (excess: "
                     f"{verdict(abs(exc_cross - PAPER_CROSSING_M) <= 2e-3)}) |")
        cross = num(r, "jam_radius_axis_m")
        spread = num(r, "jam_radius_spread_m")
        st = r.get("jam_radius_status")
        lines.append(f"| 5b | R_jam crosses zero near r' ~ 11 d, independent of depth | headline crossing (>= 3 depths, "
                     f"none censored) within 11 +- 2 d, spread over depths < 2 d | status {st}; crossing "
                     f"{cross * MM:.3g} d, spread {spread * MM:.2g} d, {r.get('jam_depths_found')} depths found, "
                     f"{r.get('jam_depths_beyond')} censored, {r.get('jam_depths_no_excess')} without excess; excess: "
                     f"{r.get('jam_excess_radius_status')} {num(r, 'jam_excess_radius_found_mean_m') * MM:.3g} d | "
                     f"{verdict(st == 'measured' and abs(cross - PAPER_CROSSING_M) <= 2e-3 and spread < 2e-3)} |")
    rad = [(p["phi"], num(p["res"], "jam_radius_axis_m"), num(p["res"], "jam_radius_stderr_m")) for p in g142
           if p["res"].get("jam_radius_status") == "measured"]
    if rad:
        sr, er = slope_with_error(*zip(*rad)) if len(rad) >= 3 else (math.nan, math.nan)
        lines.append(f"| 6 | the jammed radius nDg rises with phi | slope > 2 standard errors over >= 3 packings with a "
                     f"headline radius | {len(rad)} packings with a headline radius; slope {sr:.3g} +- {er:.3g} m | "
                     f"{verdict(sr > 2 * er, not math.isfinite(sr))} |")
    else:
        lines.append("| 6 | the jammed radius nDg rises with phi | slope > 2 standard errors over >= 3 packings with a "
                     "headline radius | no packing has a headline radius | not reproduced |")
    zone = [(p["phi"],) + p["profiles"]["R_jam_excess"] for p in g142 if "R_jam_excess" in p["profiles"]]
    if zone:
        txt = "; ".join(f"phi {phi:.4f}: excess next to the rod {m:+.3f} +- {e:.3f}, "
                        + (f"zone to {c * MM:.3g} d" if math.isfinite(c) else ("no zone (the pull unloads the grains "
                                                                               "next to the rod)" if m < 0 else
                                                                               "zone beyond the last window"))
                        for phi, m, e, c in sorted(zone))
        sizes = [(phi, c if math.isfinite(c) else (0.0 if m < 0 else math.inf)) for phi, m, e, c in sorted(zone)]
        # No zone (size 0) at several loose packings is no contradiction: the size must never fall
        # with phi and must be larger at the densest packing than at the loosest.
        rising = len(sizes) >= 2 and all(b[1] >= a[1] for a, b in zip(sizes, sizes[1:])) and sizes[-1][1] > sizes[0][1]
        lines.append(f"| 6b | the zone grows with phi (pull-induced excess) | the depth-averaged excess profile's zero "
                     f"crossing (0 where the excess is negative next to the rod) never falls with phi and is larger at "
                     f"the densest than at the loosest packing, >= 3 packings | {txt} | "
                     f"{verdict(rising, len(sizes) < 3)} |")
    (out / f"claims{suffix}.md").write_text("\n".join(lines) + "\n")
    return lines


def pieces_table(pieces, out):
    """pieces.md: every finished piece with its cost, from the committed copies (docs/validation.md)."""
    lines = ["| piece | Dg/D | phi_core (target) | grains | preparation | withdrawal | <F> [mN] | steady window | "
             "engine (pull) |", "|---|---|---|---|---|---|---|---|---|"]
    for p in sorted(pieces, key=lambda q: (not is_study(q), q["ratio"], q["target"], q["piece"])):
        cal = p["prep"].get("calibration", {})
        beds = len(cal.get("bed_attempts", [])) or 1
        # The piece that prepared its bed logged the `prepare` command (validation/paper_scale.sh).
        log = p["dir"] / "commands.txt"
        made = log.exists() and " prepare " in log.read_text()
        prep = f"{beds} bed{'s' if beds > 1 else ''}, {p['prep_wall_s'] / 60:.1f} min" if made else "shared"
        run = p["run"]
        pull = (f"{num(run, 'steps'):.3g} steps, {num(run, 'withdrawal_wall_s') / 60:.1f} min, "
                f"{num(run, 'particle_steps_per_s'):.3g} p-steps/s")
        r = p["res"]
        lines.append(f"| {p['piece']} | {p['ratio']:g} | {p['phi']:.4f} ({p['target']:g}) | "
                     f"{int(num(r, 'n_grains')):,} | {prep} | {pull} | {p['F'] * MN:.3g} +- {p['F_err'] * MN:.2g} | "
                     f"{r.get('steady_verdict')} ({100 * num(r, 'steady_relative_change'):.0f} %) | "
                     f"{run.get('git_commit', '?')} |")
    (out / "pieces.md").write_text("\n".join(lines) + "\n")


def shortcuts(pieces, ref, out):
    """shortcuts.md: each cheaper setting against the reference piece (same bed), with the rule
    that makes it safe: <F> within the combined standard error of the two records (block means)
    and the depth-averaged excess crossing within 1 d (d = 1 mm)."""
    lines = ["| piece | setting | inertial number | <F> [mN] | d<F>/<F> | rms dF(dz) / <F> | d(mean F) over the shared travel | "
             "N_jam (LAMMPS split) [mN] | excess crossing [d] | withdrawal wall time [s] | fewer steps | safe |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    if ref is None:
        (out / "shortcuts.md").write_text("no reference piece\n")
        return lines

    def shared_records(p):
        """Both records F(dz) at the reference's samples over the travel both cover."""
        a, b = p["ts"], ref["ts"]
        if not a or not b:
            return None
        top = min(a["rod_displacement_m"].max(), b["rod_displacement_m"].max())
        x = b["rod_displacement_m"][b["rod_displacement_m"] <= top]
        return np.interp(x, a["rod_displacement_m"], a["force_N"]), np.interp(x, b["rod_displacement_m"], b["force_N"])

    def record_difference(p):
        """rms of F(dz) - F_ref(dz) over the travel both records cover, over <F>_ref."""
        both = shared_records(p)
        return math.nan if both is None else float(np.sqrt(np.mean((both[0] - both[1]) ** 2)) / ref["F"])

    def shared_mean_difference(p):
        """Mean F over the travel both records cover against the reference's over the same travel:
        the comparison of <F> for a piece pulled less far (1x over 0.3 d), whose steady window
        lies elsewhere in the record than the reference's."""
        both = shared_records(p)
        return math.nan if both is None else float(np.mean(both[0]) / np.mean(both[1]) - 1)

    def row(p, setting):
        dF = (p["F"] - ref["F"]) / ref["F"]
        err = math.hypot(p["F_err"], ref["F_err"]) if math.isfinite(p["F_err"]) else math.nan
        c, c0 = p["profiles"].get("R_jam_excess", (0, 0, math.nan))[2], ref["profiles"].get("R_jam_excess", (0, 0, math.nan))[2]
        same_f = abs(p["F"] - ref["F"]) <= 2 * err if math.isfinite(err) else False
        same_c = abs(c - c0) <= 1e-3 if math.isfinite(c) and math.isfinite(c0) else False
        cheaper = ref["steps"] / p["steps"] if p["steps"] > 0 else math.nan
        # Another travel puts the steady window elsewhere in the record: <F> and the edge are then
        # not the reference's quantities, and the records over the shared travel decide.
        travel = p["scenario"].get("withdrawal", {}).get("travel_m", math.nan)
        ref_travel = ref["scenario"].get("withdrawal", {}).get("travel_m", math.nan)
        verdict_text = ("n/a (other travel: compare the records)" if abs(travel - ref_travel) > 1e-12 else
                        ("yes" if same_f and same_c else "no"))
        return (f"| {p['piece']} | {setting} | {num(p['res'], 'inertial_number'):.2g} | {p['F'] * MN:.4g} | "
                f"{100 * dF:+.2g} % (2 sigma {200 * err / ref['F']:.2g} %) | {100 * record_difference(p):.2g} % | "
                f"{100 * shared_mean_difference(p):+.2g} % | "
                f"{num(p['res'], 'N_jam_lammps_N') * MN:.4g} | {c * MM:.3g} | {p['pull_wall_s']:.0f} | {cheaper:.2g}x | "
                f"{verdict_text} |")

    lines.append(row(ref, "reference: 10x the paper's speed, dt, 51 d container, 0.6 d"))
    # Only the reference's grain size: a piece of another is not a shortcut of this bed.
    for p in sorted((q for q in pieces if not is_study(q) and abs(q["ratio"] - ref["ratio"]) < 0.05),
                    key=lambda q: q["piece"]):
        w = p["scenario"].get("withdrawal", {})
        sim = p["scenario"].get("simulation", {})
        setting = (f"{w.get('speed_m_s', math.nan) / 9.899494937e-05:.3g}x the paper's speed, "
                   f"{w.get('travel_m', math.nan) * MM:.2g} d")
        if sim.get("time_step_s", 0) > 1.5 * 1.0101525445522107e-06:
            setting += f", {sim['time_step_s'] / 1.0101525445522107e-06:.3g} dt"
        cd = p["scenario"].get("container", {}).get("diameter_m", 0.051)
        if abs(cd - 0.051) > 1e-9:
            setting += f", container {cd * MM:.3g} d"
        lines.append(row(p, setting))
    (out / "shortcuts.md").write_text("\n".join(lines) + "\n")
    return lines


def paper_length_table(pieces, out):
    """paper_length.md: each paper-length pull (5 d) beside the 0.6 d study piece of the same bed:
    <F>, the steady window's verdict, N_jam and mu_direct, so that the bias of the short pulls
    and whether 5 d reach a steady state can be read off."""
    lines = ["| bed: Dg/D, phi_core | piece | travel [d] | <F> [mN] | steady window | change of F (h_1/h)^2 | "
             "period of F(dz) [d] | measured depth [d] | N_jam (LAMMPS split) [mN] | mu_direct | "
             "jammed radius [d] (status) | excess next to the rod | withdrawal wall time [min] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    # The same bed, not the same name: pieces that withdraw one bed copy its preparation.json, so
    # the grain size, phi_core and grain count together name it (a target and a seed do not: the
    # gas bed and the plain bed at 0.59 share both, and so do the three grain sizes).
    def bed(p):
        return (p["ratio"], p["prep"].get("phi_core"), p["prep"].get("grains_kept"))

    study = {bed(p): p for p in pieces if is_study(p)}
    for q in sorted((p for p in pieces if is_paper_length(p)), key=lambda p: (p["ratio"], p["phi"])):
        short = study.get(bed(q))
        for p in ([short] if short else []) + [q]:
            r = p["res"]
            w = p["scenario"].get("withdrawal", {})
            exc = p["profiles"].get("R_jam_excess", (math.nan, math.nan, math.nan))
            lines.append(f"| {q['ratio']:.3g}, {q['phi']:.4f} | {p['piece']} | {w.get('travel_m', math.nan) * MM:.2g} | "
                         f"{p['F'] * MN:.3g} +- {p['F_err'] * MN:.2g} | {r.get('steady_verdict')} "
                         f"({100 * num(r, 'steady_relative_change'):.0f} %) | {100 * p['drift_depth_corrected']:+.0f} % | "
                         f"{p['period_m'] * MM:.3g} | {num(r, 'measured_depth_m') * MM:.3g} | "
                         f"{num(r, 'N_jam_lammps_N') * MN:.3g} | "
                         f"{num(r, 'mu_direct'):.3f} | {num(r, 'jam_radius_found_mean_m') * MM:.3g} "
                         f"({r.get('jam_radius_status')}) | {exc[0]:+.3f} +- {exc[1]:.3f} | {p['pull_wall_s'] / 60:.1f} |")
    (out / "paper_length.md").write_text("\n".join(lines) + "\n")
    return lines


def replicas(pieces, out):
    """replicas.md: the packings prepared with two or more seeds (another seed: another bed), and
    how far apart their <F> are, beside the block standard error of one record: the seed-to-seed
    scatter is the error bar a phi trend must clear."""
    lines = ["| Dg/D | target phi_core | replicas: phi_core, <F> [mN] | mean <F> [mN] | replica spread (std) [mN] | "
             "spread / mean | block error of one record [mN] |", "|---|---|---|---|---|---|---|"]
    groups = {}
    for p in pieces:
        groups.setdefault((p["ratio"], p["target"]), []).append(p)
    for (ratio, target), g in sorted(groups.items()):
        if len(g) < 2:
            continue
        f = np.array([q["F"] for q in g])
        spread = float(np.std(f, ddof=1))
        each = "; ".join(f"{q['piece'].rsplit('_', 1)[-1]}: {q['phi']:.4f}, {q['F'] * MN:.3g}" for q in g)
        block = float(np.nanmean([q["F_err"] for q in g]))
        lines.append(f"| {ratio:g} | {target:g} | {each} | {f.mean() * MN:.3g} | {spread * MN:.2g} | "
                     f"{100 * spread / f.mean():.2g} % | {block * MN:.2g} |")
    if len(lines) == 2:
        lines.append("| | | no packing with two seeds yet | | | | |")
    (out / "replicas.md").write_text("\n".join(lines) + "\n")
    return lines


def main(results, out):
    results, out = pathlib.Path(results), pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pieces = load(results)
    if not pieces:
        sys.exit(f"paper_scale_report: no finished piece in {results}")
    study = [p for p in pieces if is_study(p)]
    write_summary(pieces, out)
    pieces_table(pieces, out)
    fig_force_records(pieces, out)
    fig_speed_records(pieces, out)
    fig6(study, out)
    ref = reference(study)
    h = fig7(ref, study, out)
    for line in claims(study, ref, h, out):
        print(line)
    # The shortcuts withdraw the bed of r1.42_phi0.620_s1 (validation/paper_scale.tsv): that piece
    # is their reference, whichever replica lies closest to the paper's phi.
    short_ref = next((p for p in study if p["piece"] == "r1.42_phi0.620_s1"), ref)
    for line in shortcuts(pieces, short_ref, out):
        print(line)
    for line in replicas(study, out):
        print(line)
    # The paper-length series: the same figures and rules over 5 d of travel (suffix _5d).
    long = [p for p in pieces if is_paper_length(p)]
    if long:
        fig_force_records(long, out, "_5d")
        fig6(long, out, "_5d")
        ref5 = reference(long)
        h5 = fig7(ref5, long, out, "_5d")
        for line in claims(long, ref5, h5, out, "_5d"):
            print(line)
        paper_length_table(pieces, out)


def update_docs(doc, out):
    """Put pieces.md, claims.md and shortcuts.md between their markers in `doc`
    (<!-- begin NAME --> ... <!-- end NAME -->), so that docs/validation.md shows the tables the
    committed results give."""
    doc = pathlib.Path(doc)
    text = doc.read_text()
    for name in ("pieces.md", "claims.md", "shortcuts.md", "replicas.md", "claims_5d.md", "paper_length.md"):
        if not (out / name).exists():
            continue
        begin, end = f"<!-- begin {name} -->", f"<!-- end {name} -->"
        if begin not in text or end not in text:
            sys.exit(f"paper_scale_report: {doc} has no {begin} ... {end} block")
        head, rest = text.split(begin, 1)
        _, tail = rest.split(end, 1)
        text = head + begin + "\n" + (out / name).read_text() + end + tail
    doc.write_text(text)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--docs=")]
    docs = [a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("--docs=")]
    res_dir = args[0] if args else "validation/results/paper_scale"
    out_dir = args[1] if len(args) > 1 else res_dir
    main(res_dir, out_dir)
    for d in docs:
        update_docs(d, pathlib.Path(out_dir))
