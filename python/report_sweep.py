#!/usr/bin/python3
"""Draw a sweep's family of results: the paper's Fig. 6a-c and Fig. 7c.

Usage: /usr/bin/python3 python/report_sweep.py SWEEP_DIR OUT_DIR

Reads SWEEP_DIR/summary.csv (written by `rodpull sweep` / `rodpull sweep --collect`: one row per
run, its axis values and every result.json key). Runs that differ only in simulation.seed are
replicas: each point is their mean, the error bar their standard deviation (a single run shows
the standard deviation of its steady force, or for the jammed radius the spread of its crossings
over the buried depths). Writes fig6a_force, fig6b_normal_force,
fig6c_mu_jam and fig7c_jam_radius as PNG and PDF (and fig_vibration for a sweep over the
container's vibration: <F>/<F>_0 and N_jam/N_jam,0 against Gamma at each frequency, the
jammed radius beside; fig_gas for a sweep over the gas's flow: <F>/<F>_0 and N_jam/N_jam,0
against U/U_mf, the jammed radius beside), and OUT_DIR/index.html. A quantity the runs
did not record is listed as missing on the index page rather than drawn.
"""
import html
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rodpull  # noqa: E402
from report_common import save_figure  # noqa: E402


def number(r, key):
    try:
        return float(r[key])
    except (KeyError, TypeError, ValueError):
        return float("nan")


def packing(r):
    phi = number(r, "phi_core")
    return phi if phi > 0 else number(r, "phi_global")


def points(rows, axes, ykey, yerr_key=None, scale=1.0):
    """(ratio -> arrays phi, phi_err, y, y_err) with replicas (seed) merged."""
    groups = {}
    for r in rows:
        y = number(r, ykey)
        if not np.isfinite(y):
            continue
        key = tuple((a, r[a]) for a in axes if a != "simulation.seed")
        groups.setdefault(key, []).append(r)
    by_ratio = {}
    for members in groups.values():
        ratio = round(number(members[0], "grain_diameter_m") / number(members[0], "rod_diameter_m"), 4)
        phis = np.array([packing(m) for m in members])
        ys = np.array([number(m, ykey) for m in members]) * scale
        if len(members) > 1:
            ye = ys.std(ddof=1)
        elif yerr_key == "n_jam_spread":
            # The jammed radius of one run: the standard error of its crossings over the depths.
            ye = number(members[0], "jam_radius_stderr_m") / number(members[0], "grain_diameter_m")
        elif yerr_key is not None:
            ye = number(members[0], yerr_key) * scale
        else:
            ye = 0.0
        pe = phis.std(ddof=1) if len(members) > 1 else 0.0
        by_ratio.setdefault(ratio, []).append((phis.mean(), pe, ys.mean(), ye if np.isfinite(ye) else 0.0))
    out = {}
    for ratio, pts in by_ratio.items():
        pts.sort()
        out[ratio] = tuple(np.array(c) for c in zip(*pts))
    return out


VIBRATION_AXES = ("vibration.gamma", "vibration.amplitude_m", "vibration.frequency_hz", "simulation.seed")


def shaken_force(r):
    """<F> of a run: over whole periods of its vibration where it has them, else the steady mean."""
    f = number(r, "force_mean_whole_periods_N")
    return f if np.isfinite(f) else number(r, "force_mean_N")


def vibration_series(rows, axes, value):
    """(label -> arrays gamma, ratio mean, ratio std): value(r) / value of the unshaken runs
    (Gamma 0) with the same other axes, replicas (seed) merged, one series per frequency and
    setting of the other axes."""
    base, shaken = {}, {}
    for r in rows:
        key = tuple((a, r[a]) for a in axes if a not in VIBRATION_AXES)
        if number(r, "vibration_gamma") == 0.0:
            base.setdefault(key, []).append(value(r))
        else:
            shaken.setdefault((key, number(r, "vibration_frequency_hz")), {}).setdefault(
                round(number(r, "vibration_gamma"), 9), []).append(value(r))
    out = {}
    for (key, f), by_gamma in sorted(shaken.items()):
        ref = np.nanmean(base[key]) if key in base else float("nan")
        label = f"f = {f:g} Hz" + "".join(f", {a.split('.')[-1]} {v}" for a, v in key)
        g = sorted(by_gamma)
        ratios = [np.array(by_gamma[x]) / ref for x in g]
        out[label] = (np.array([0.0] + g), np.array([1.0] + [x.mean() for x in ratios]),
                      np.array([0.0] + [x.std(ddof=1) if len(x) > 1 else 0.0 for x in ratios]))
    return out


def draw_jam_radius(ax, rows, xkey, xlabel):
    """Each run's jammed radius (mean over the depths with a crossing) against xkey."""
    for r in rows:
        y = number(r, "jam_radius_found_mean_m") / number(r, "grain_diameter_m")
        if np.isfinite(y):
            ax.plot(number(r, xkey), y, "o" if r.get("jam_radius_status", "") == "measured" else "x", color="C0")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"jammed radius / $D_g$")
    ax.set_title("o: measured, x: not a headline value", fontsize=8)


def draw_vibration(rows, axes, out, written, missing):
    if not any(number(r, "vibration_gamma") == 0.0 for r in rows):
        missing.append("vibration figure: no unshaken run (vibration.gamma = 0) to normalise by")
        return
    fig, axs = plt.subplots(1, 3, figsize=(13, 4.2))
    panels = [(shaken_force, r"$\langle F\rangle / \langle F\rangle_0$"),
              (lambda r: number(r, "N_jam_N"), r"$N_{jam} / N_{jam,0}$")]
    for ax, (value, ylabel) in zip(axs, panels):
        for label, (g, y, ye) in vibration_series(rows, axes, value).items():
            ax.errorbar(g, y, yerr=ye, fmt="o-", capsize=2, ms=5, label=label)
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_xlabel(r"$\Gamma = A (2\pi f)^2 / g$")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7)
    draw_jam_radius(axs[2], rows, "vibration_gamma", r"$\Gamma$")
    save_figure(fig, out, "fig_vibration",
                r"The container vibrated during the withdrawal: $\langle F\rangle$ and $N_{jam}$ relative to the "
                r"unshaken bed, and the jammed radius, against $\Gamma$", written)


GAS_AXES = ("gas.superficial_velocity_m_s", "gas.velocity_over_umf", "simulation.seed")


def draw_gas(rows, axes, out, written, missing):
    """<F> and N_jam relative to the run without gas (U = 0) of the same other axes, against U/U_mf."""
    base, blown = {}, {}
    for r in rows:
        key = tuple((a, r[a]) for a in axes if a not in GAS_AXES)
        u = number(r, "gas_velocity_over_umf")
        (base.setdefault(key, []) if u == 0.0 else blown.setdefault(key, {}).setdefault(round(u, 9), [])).append(r)
    if not base:
        missing.append("gas figure: no run without gas (U = 0) to normalise by")
        return
    fig, axs = plt.subplots(1, 3, figsize=(13, 4.2))
    for ax, ykey, ylabel in ((axs[0], "force_mean_N", r"$\langle F\rangle / \langle F\rangle_0$"),
                             (axs[1], "N_jam_N", r"$N_{jam} / N_{jam,0}$")):
        for key, by_u in sorted(blown.items()):
            if key not in base:
                continue
            ref = np.nanmean([number(r, ykey) for r in base[key]])
            us = sorted(by_u)
            ratios = [np.array([number(r, ykey) for r in by_u[u]]) / ref for u in us]
            label = ", ".join(f"{a.split('.')[-1]} {v}" for a, v in key) or "all"
            ax.errorbar([0.0] + us, [1.0] + [x.mean() for x in ratios],
                        yerr=[0.0] + [x.std(ddof=1) if len(x) > 1 else 0.0 for x in ratios],
                        fmt="o-", capsize=2, ms=5, label=label)
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_xlabel(r"$U / U_{mf}$")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7)
    draw_jam_radius(axs[2], rows, "gas_velocity_over_umf", r"$U / U_{mf}$")
    save_figure(fig, out, "fig_gas", r"Gas blown up through the bed during the withdrawal: $\langle F\rangle$ and "
                r"$N_{jam}$ relative to the bed without gas, against $U/U_{mf}$", written)


def main(sweep_dir, out_dir):
    sweep_dir, out = pathlib.Path(sweep_dir), pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sweep = rodpull.load_sweep(sweep_dir)
    rows = sweep.finished.to_dict("records")
    if not rows:
        sys.exit("report_sweep: no finished run in %s/summary.csv" % sweep_dir)
    header = list(sweep.summary.columns)
    axes = sweep.axes
    ratios = sorted({round(number(r, "grain_diameter_m") / number(r, "rod_diameter_m"), 4) for r in rows})
    colours = dict(zip(ratios, plt.cm.viridis(np.linspace(0.0, 0.85, max(len(ratios), 1)))))
    x_label = r"packing fraction $\phi$ (core region)" if all(packing(r) == number(r, "phi_core") for r in rows) \
        else r"packing fraction $\phi$ (core, or global where the core is empty)"
    written, missing = [], []

    def needs(*keys):
        absent = [k for k in keys if k not in header or not any(np.isfinite(number(r, k)) for r in rows)]
        return absent

    def draw(name, title, ylabel, series, log=False):
        fig, ax = plt.subplots(figsize=(6, 4.2))
        for label_fmt, ykey, err, style, scale in series:
            for ratio, (phi, pe, y, ye) in sorted(points(rows, axes, ykey, err, scale).items()):
                ax.errorbar(phi, y, xerr=pe, yerr=ye, fmt=style, color=colours[ratio], capsize=2, ms=5,
                            label=label_fmt.format(ratio=ratio))
        if log:
            ax.set_yscale("log")
        ax.set_xlabel(x_label)
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7)
        save_figure(fig, out, name, title, written)

    ratio_label = r"$D_g/D$ = {ratio:g}"
    if not needs("force_mean_N"):
        draw("fig6a_force", r"Fig. 6a: steady withdrawal force $\langle F\rangle$ vs $\phi$",
             r"$\langle F\rangle$ [N]", [(ratio_label, "force_mean_N", "force_std_N", "o-", 1.0)], log=True)
    else:
        missing.append("Fig. 6a: force_mean_N")
    absent = needs("N_jam_N", "N_hydro_N")
    if not absent:
        draw("fig6b_normal_force", r"Fig. 6b: normal force on the rod, $N_{jam}$ (filled) and $N_{hydro}$ (open)",
             "normal force [N]", [(r"$N_{{jam}}$, " + ratio_label, "N_jam_N", None, "o-", 1.0),
                                  (r"$N_{{hydro}}$, " + ratio_label, "N_hydro_N", None, "s--", 1.0)], log=True)
    else:
        missing.append("Fig. 6b: " + ", ".join(absent))
    absent = needs("mu_jam")
    if not absent:
        draw("fig6c_mu_jam", r"Fig. 6c: friction coefficient $\mu_{jam} = \langle F\rangle / N_{jam}$ vs $\phi$",
             r"$\mu_{jam}$", [(ratio_label, "mu_jam", None, "o-", 1.0)])
    else:
        missing.append("Fig. 6c: " + ", ".join(absent))
    absent = needs("n_jam")
    if not absent:
        draw("fig7c_jam_radius", r"Fig. 7c: jammed radius $n$ (grain diameters) vs $\phi$",
             r"jammed radius $n = r_{jam}/D_g$", [(ratio_label, "n_jam", "n_jam_spread", "o-", 1.0)])
    else:
        missing.append("Fig. 7c: " + ", ".join(absent))

    # A sweep over the container's vibration (issue 29): <F>/<F>_0 against Gamma at each
    # frequency, with N_jam/N_jam,0 and the jammed radius beside it.
    if any(a in axes for a in ("vibration.gamma", "vibration.amplitude_m", "vibration.frequency_hz")):
        absent = needs("vibration_gamma", "force_mean_N")
        if absent:
            missing.append("vibration figure: " + ", ".join(absent))
        else:
            draw_vibration(rows, axes, out, written, missing)

    # A sweep over the gas's flow: <F>/<F>_0 against U/U_mf.
    if any(a.startswith("gas.") for a in axes):
        absent = needs("gas_velocity_over_umf", "force_mean_N")
        if absent:
            missing.append("gas figure: " + ", ".join(absent))
        else:
            draw_gas(rows, axes, out, written, missing)

    items = "".join(f'<h2>{html.escape(t)}</h2><img src="{n}.png" alt="{n}"><p><a href="{n}.pdf">PDF</a></p>'
                    for n, t in written)
    miss = "".join(f"<li>{html.escape(m)} not in summary.csv</li>" for m in missing)
    (out / "index.html").write_text(
        "<!doctype html><meta charset='utf-8'><title>rodpull sweep report</title>"
        f"<h1>Sweep {html.escape(str(sweep_dir))}: {len(rows)} finished runs</h1>"
        f"<p>axes: {html.escape(', '.join(axes))}; replicas (simulation.seed) are averaged, "
        "error bars are their standard deviation.</p>" + items + (f"<ul>{miss}</ul>" if miss else ""))
    print("\n".join(f"{out / n}.png" for n, _ in written))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
