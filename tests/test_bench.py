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


def test_bench_physics_quick(capsys):
    assert _load("bench_physics").main(["--quick", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "feasible plans replayed" in out and "instances with a mismatch: none" in out
    assert "blind plans FILT rejects as unstackable" in out


def test_physics_table_quick(tmp_path):
    import json

    from typer.testing import CliRunner

    from seeplan.cli import app

    r = CliRunner().invoke(app, ["physics", "table", "--quick", "--trials", "5", "--workers", "1", "--json", "--out",
                                    str(tmp_path)])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    agree = sum(p["rule"] == p["physics"] for p in out["pairs"])
    assert len(out["pairs"]) == 24 and out["agreement"] == round(agree / 24, 4) and out["parameters"]["trials"] == 5
    # the rule is not trivially physics: each of its verdicts is stated, and some pair stands in MuJoCo
    assert any(p["physics"] for p in out["pairs"]) and all(isinstance(p["rule"], bool) for p in out["pairs"])
    assert (tmp_path / "physics.png").is_file() and (tmp_path / "summary.txt").read_text().startswith("rule and")
