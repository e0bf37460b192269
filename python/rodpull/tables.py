"""CSV tables of rodpull (timeseries.csv, summary.csv, the validation tables) as DataFrames.

Column names carry their SI unit as a suffix (`force_N`, `time_s`, `speed_m_s`); the parsed units
go to `DataFrame.attrs["units"]` so that they travel with the frame instead of being guessed again.
"""
import pandas as pd

# Longest suffix first: "_m_s" before "_s", "_N_s" before "_s".
_SUFFIXES = [
    ("_kg_m3", "kg/m^3"), ("_m_s2", "m/s^2"), ("_m_s", "m/s"), ("_N_s", "N/s"), ("_rad_s", "rad/s"),
    ("_Pa", "Pa"), ("_J", "J"), ("_N", "N"), ("_kg", "kg"), ("_m", "m"), ("_s", "s"),
]
# Dimensionless columns named after what they are scaled by (never SI: an extra, named column).
_SCALED = {"_rho_g_d3": "rho g d^3", "_rho_g_d": "rho g d", "_d": "d"}


def unit_of(column):
    """The unit a rodpull column name declares: 'N' for force_N, 'rho g d^3' for force_rho_g_d3,
    '1' for a count or a ratio (no unit suffix)."""
    for suffix, unit in _SCALED.items():
        if column.endswith(suffix):
            return unit
    for suffix, unit in _SUFFIXES:
        if column.endswith(suffix):
            return unit
    return "1"


def read_table(path):
    """A CSV file as a DataFrame; numbers parsed, empty cells as NaN, units in .attrs['units']."""
    frame = pd.read_csv(path)
    frame.attrs["units"] = {c: unit_of(c) for c in frame.columns}
    frame.attrs["source"] = str(path)
    return frame
