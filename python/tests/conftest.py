"""One tiny run and one tiny sweep, made once per session with the rodpull under test ($RODPULL,
as ctest sets it), in a temporary directory."""
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
import rodpull  # noqa: E402

# A bed 12 mm wide and 20 mm high with the rod 8 mm deep, pulled 20 um: ~1,100 particles, ~5 s.
TINY = {
    "container.diameter_m": 0.012, "container.fill_height_m": 0.02, "rod.depth_m": 0.008,
    "rod.above_m": 0.004, "preparation.relax_block_steps": 5000, "preparation.final_steps": 5000,
    "withdrawal.travel_m": 2e-5, "output.dump_every": 10000,
}


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "tiny"
    return rodpull.run(out, set=TINY, threads=1)


@pytest.fixture(scope="session")
def tiny_sweep(tmp_path_factory):
    base = tmp_path_factory.mktemp("sweeps")
    lines = ["[sweep]", "threads_per_run = 1", "[set]"]
    lines += [f'"{k}" = {v!r}' for k, v in TINY.items()]
    lines += ["[axes]", '"preparation.mu_prep" = [0.05, 1.0]']
    (base / "tiny.toml").write_text("\n".join(lines) + "\n")
    return rodpull.sweep(base / "tiny.toml", base / "out", jobs=1)
