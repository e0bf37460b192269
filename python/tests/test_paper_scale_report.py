"""The paper-scale report's record measures (validation/paper_scale_report.py) on synthetic
records with known answers: F = c h^2 (1 + a sin(2 pi dz / p)) over 5 d of travel, h = h0 - dz."""
import importlib.util
import math
import pathlib

import numpy as np

_REPORT = pathlib.Path(__file__).resolve().parents[2] / "validation" / "paper_scale_report.py"
_spec = importlib.util.spec_from_file_location("paper_scale_report", _REPORT)
report = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(report)

H0 = 0.035  # the rod's depth at the start [m]


def record(period=5e-4, amplitude=0.3, travel=5e-3, n=4000, speed=2.97e-3):
    dz = np.linspace(0.0, travel, n)
    f = 1e4 * (H0 - dz) ** 2 * (1 + amplitude * np.sin(2 * np.pi * dz / period))
    return {"rod_displacement_m": dz, "force_N": f, "time_s": dz / speed}


def test_a_force_that_falls_only_with_the_depth_is_steady_once_scaled():
    ts = record()
    # A window from 0.5 d to 5 d: nine periods, three in each third, so the oscillation averages
    # out of the thirds' means and only the depth is left.
    res = {"steady_start_s": 5e-4 / 2.97e-3}
    out = report.depth_corrected_drift(ts, res, {"rod": {"depth_m": H0}})
    assert abs(out["drift_depth_corrected"]) < 0.005
    # The raw force falls with h^2: from h = 34.5 d to 30 d across the window.
    f, w = ts["force_N"], ts["time_s"] >= res["steady_start_s"]
    third = w.sum() // 3
    raw = (f[w][-third:].mean() - f[w][:third].mean()) / f[w].mean()
    assert raw < -0.15


def test_a_force_that_also_drifts_is_not():
    ts = record()
    ts["force_N"] = ts["force_N"] * (1 - 60 * ts["rod_displacement_m"])  # -30 % over 5 d beyond h^2
    res = {"steady_start_s": float(ts["time_s"][len(ts["time_s"]) // 5])}
    out = report.depth_corrected_drift(ts, res, {"rod": {"depth_m": H0}})
    assert out["drift_depth_corrected"] < -0.15


def test_the_dominant_period_is_the_washboard_of_the_record():
    for period in (5e-4, 2.5e-4, 8e-4):
        assert math.isclose(report.dominant_period(record(period=period)), period, rel_tol=0.02)
    # A record shorter than 2 d has no period.
    assert math.isnan(report.dominant_period(record(travel=1e-3)))
