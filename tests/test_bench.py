"""The benchmarks' --quick forms run and print their figures (no timing asserted)."""

import importlib.util
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_bench_int_quick(capsys):
    assert _load("bench_int").main(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "INT − bound" in out and "INT/PRE planning time" in out
    assert "infeasible plans returned by INT: 0" in out
    assert "asks fewer than the bound (impossible): 0" in out
    assert "wrongly: 0" in out
