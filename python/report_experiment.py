#!/usr/bin/python3
"""Draw the paper's Fig. 4a/4b and Fig. 8a/8b from the files `rodpull report` writes.

Usage: /usr/bin/python3 python/report_experiment.py DIR

Reads only DIR/analysis.csv (one row per run: phi, size_ratio, force_N, mu_hydro, n_fit,
n_scaled, label, ...), DIR/curves.csv (the fitted law per (Dg, D) pair) and DIR/fit.json (the
fitted parameters); docs/analysis.md documents all three. Writes fig4a_force, fig4b_mu, fig8a_n,
fig8b_collapse as PNG and PDF, and DIR/index.html. Every number is computed by rodpull; this
script only draws. Data whose `label` mentions "synthetic" are marked SYNTHETIC on every figure.
"""
import csv
import html
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
    return rows


def column(rows, name):
    return np.array([float(r[name]) for r in rows])


def groups_by_ratio(rows):
    ratios = sorted({round(float(r["size_ratio"]), 6) for r in rows})
    return ratios, [[r for r in rows if round(float(r["size_ratio"]), 6) == q] for q in ratios]


def main(out):
    out = pathlib.Path(out)
    data = read_csv(out / "analysis.csv")
    curves = read_csv(out / "curves.csv")
    fit = json.loads((out / "fit.json").read_text())
    synthetic = any("synthetic" in r.get("label", "").lower() for r in data)
    tag = "SYNTHETIC data - " if synthetic else ""
    ratios, by_ratio = groups_by_ratio(data)
    _, curves_by_ratio = groups_by_ratio(curves)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(ratios)))
    law_text = (r"fit: $\alpha$={alpha:.3g}$\pm${ea:.2g}, $n_0$={n0:.3g}$\pm${en:.2g}, "
                r"$\phi_c$={phi_c:.4g}$\pm${ep:.2g}, $\beta$={beta:.3g}$\pm${eb:.2g}, $\mu^*$={mu_star:g}").format(
        ea=fit["stderr"]["alpha"], en=fit["stderr"]["n0"], ep=fit["stderr"]["phi_c"],
        eb=fit["stderr"]["beta"], **{k: fit[k] for k in ("alpha", "n0", "phi_c", "beta", "mu_star")})
    written = []

    def save(fig, name, title):
        fig.suptitle(tag + title, fontsize=10)
        fig.text(0.5, 0.005, law_text, ha="center", va="bottom", fontsize=7)
        fig.tight_layout(rect=(0, 0.03, 1, 1))
        for ext in ("png", "pdf"):
            fig.savefig(out / f"{name}.{ext}", dpi=150)
        plt.close(fig)
        written.append((name, title))

    def by_size_ratio(ycol, ycurve, ylabel, name, title, logy=True):
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for q, rows, crows, c in zip(ratios, by_ratio, curves_by_ratio, colours):
            ax.plot(column(rows, "phi"), column(rows, ycol), "o", color=c, label=f"$D_g/D$ = {q:.3g}")
            # one curve per (Dg, D) pair; pairs that share a ratio are drawn alike
            pairs = sorted({(r["grain_diameter_m"], r["rod_diameter_m"]) for r in crows})
            for dg, d in pairs:
                sel = [r for r in crows if (r["grain_diameter_m"], r["rod_diameter_m"]) == (dg, d)]
                ax.plot(column(sel, "phi"), column(sel, ycurve), "-", color=c, lw=1)
        ax.set_xlabel(r"initial packing fraction $\phi$")
        ax.set_ylabel(ylabel)
        if logy:
            ax.set_yscale("log")
        ax.legend(fontsize=8, title="points: data; lines: fitted law (Eq. 8)", title_fontsize=7)
        save(fig, name, title)

    by_size_ratio("force_N", "force_N", r"steady force $\langle F\rangle$ [N]", "fig4a_force",
                  r"Fig. 4a: $\langle F\rangle$ vs $\phi$")
    by_size_ratio("mu_hydro", "mu_hydro", r"$\mu = \langle F\rangle / N_\mathrm{hydro}$", "fig4b_mu",
                  r"Fig. 4b: $\mu$ vs $\phi$")
    by_size_ratio("n_fit", "n", r"jammed radius $n$ (Eq. 6) [grain diameters]", "fig8a_n",
                  r"Fig. 8a: $n$ vs $\phi$")

    # Fig. 8b: the collapse n (Dg/D)^alpha = n0 (phi_c - phi)^-beta, with the log-log inset.
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for q, rows, c in zip(ratios, by_ratio, colours):
        ax.plot(column(rows, "phi"), column(rows, "n_scaled"), "o", color=c, label=f"$D_g/D$ = {q:.3g}")
    crv = curves_by_ratio[0]
    ax.plot(column(crv, "phi"), column(crv, "n_scaled"), "-", color="0.5", lw=2, label="fit, Eq. 7")
    ax.set_xlabel(r"initial packing fraction $\phi$")
    ax.set_ylabel(r"$n\,(D_g/D)^{\alpha}$")
    # the curve diverges at phi_c: keep the data, not the divergence, in view
    ax.set_ylim(0, 1.3 * column(data, "n_scaled").max())
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    inset = ax.inset_axes([0.16, 0.47, 0.38, 0.48])
    for rows, c in zip(by_ratio, colours):
        inset.loglog(fit["phi_c"] - column(rows, "phi"), column(rows, "n_scaled"), "o", color=c, ms=3)
    gap = fit["phi_c"] - column(crv, "phi")
    inset.loglog(gap, column(crv, "n_scaled"), "-", color="0.5", lw=1.5)
    inset.set_xlabel(r"$\phi_c - \phi$", fontsize=7)
    inset.set_ylabel(r"$n\,(D_g/D)^{\alpha}$", fontsize=7)
    inset.tick_params(labelsize=6, which="both")
    # The gap spans about one decade: with log ticks alone the axis would show one number.
    lo, hi = inset.get_xlim()
    inset.set_xticks([t for t in (0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2) if lo <= t <= hi])
    inset.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    inset.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    save(fig, "fig8b_collapse", r"Fig. 8b: collapse $n (D_g/D)^\alpha$ vs $\phi$")

    items = "\n".join(
        f'<h2>{html.escape(t)}</h2><p><img src="{n}.png" width="600"> <a href="{n}.pdf">PDF</a></p>'
        for n, t in written)
    rows_text = html.escape(json.dumps(fit, indent=2))
    warning = "<p><b>These figures show SYNTHETIC data, not measurements.</b></p>" if synthetic else ""
    (out / "index.html").write_text(
        f"<!doctype html><html><head><meta charset='utf-8'><title>rodpull report</title></head><body>"
        f"<h1>rodpull experiment report</h1>{warning}<p>{len(data)} runs. Derived table: "
        f"<a href='analysis.csv'>analysis.csv</a>; law curves: <a href='curves.csv'>curves.csv</a>; "
        f"fit: <a href='fit.json'>fit.json</a></p><pre>{rows_text}</pre>{items}</body></html>\n")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: report_experiment.py DIR")
    main(sys.argv[1])
