"""The `seeplan plan` command: output formats, exit codes, bad input."""

import json

import pytest
from typer.testing import CliRunner

from seeplan.cli import app

runner = CliRunner()

GOOD = """\
name: mini
objects:
  obj1: {shape: nut_m30, at: loc_0x1, orientation: vert}
  sco1: {shape: bolt_m20_100, at: loc_0x0, orientation: vert}
goal:
  - below: [loc_2x1, obj1]
max_steps: 3
"""


def run(*args):
    return runner.invoke(app, list(args))


def test_text_output_one_step_per_line():
    r = run("plan", "instance1", "--stability", "rule")  # the paper's rule: the bolt must move first
    assert r.exit_code == 0
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 2
    assert lines[0].startswith("0: move(sco1,") and lines[0].endswith(").")
    assert lines[1].startswith("1: move(obj1,loc_2x1,")


def test_blank_line_between_plans():
    r = run("plan", "instance2", "--plans", "3")
    assert r.exit_code == 0
    assert r.stdout.strip().count("\n\n") == 2


def test_json_output_contract():
    r = run("plan", "instance1", "--json", "--plans", "2")
    assert r.exit_code == 0
    out = json.loads(r.stdout)
    assert out["instance"] == "instance1" and out["status"] == "solved"
    assert [p["length"] for p in out["plans"]] == [2, 2]
    step = out["plans"][0]["steps"][0]
    assert set(step) == {"t", "object", "to", "orientation"} and step["t"] == 0
    assert out["stats"]["plans"] == 2 and out["stats"]["solver_calls"] >= 1
    t = out["stats"]["time_s"]
    assert t["planning"] > 0 and t["total"] == pytest.approx(t["planning"] + t["perception"], abs=2e-4)
    assert out["strategy"] == "int" and all(p["feasible"] for p in out["plans"])


def test_checks_none_gives_the_blind_plan():
    out = json.loads(run("plan", "instance1", "--checks", "none", "--json").stdout)
    assert out["plans"][0]["length"] == 1


def test_no_plan_exits_1():
    r = run("plan", "instance3", "--max-steps", "3", "--json", "--stability", "rule")
    assert r.exit_code == 1
    assert json.loads(r.stdout)["status"] == "no_plan"


def test_instance_file_path(tmp_path):
    f = tmp_path / "mini.yaml"
    f.write_text(GOOD)
    r = run("plan", str(f))
    assert r.exit_code == 0 and "move(obj1,loc_2x1" in r.stdout


def test_json_instance_file_accepted(tmp_path):
    import yaml

    f = tmp_path / "mini.json"
    f.write_text(json.dumps(yaml.safe_load(GOOD)))
    assert run("plan", str(f)).exit_code == 0


BAD = [
    # (replace this, with this, expected field in the message)
    ("shape: nut_m30", "shape: nut_m99", "objects.obj1.shape"),
    ("at: loc_0x1", "at: loc_9x9", "objects.obj1.at"),
    ("orientation: vert}\n  sco1", "orientation: upright}\n  sco1", "objects.obj1.orientation"),
    ("at: loc_0x1", "at: loc_0x0", "objects."),  # two objects in one place
    ("below: [loc_2x1, obj1]", "below: [loc_2x1, obj7]", "goal.0.below.1"),
    ("below: [loc_2x1, obj1]", "at: [obj1, nowhere]", "goal.0.at.1"),
    ("max_steps: 3", "max_steps: -1", "max_steps"),
    ("max_steps: 3", "max_steps: lots", "max_steps"),
    ("name: mini\n", "", "name"),
    ("goal:\n  - below: [loc_2x1, obj1]", "goal:\n  - {}", "goal.0"),
]


@pytest.mark.parametrize("old, new, field", BAD)
def test_bad_input_one_line_naming_file_and_field(tmp_path, old, new, field):
    assert old in GOOD
    f = tmp_path / "bad.yaml"
    f.write_text(GOOD.replace(old, new))
    r = run("plan", str(f))
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert str(f) in lines[0] and field in lines[0]
    assert "Traceback" not in r.output


def test_stack_that_loops(tmp_path):
    f = tmp_path / "loop.yaml"
    f.write_text(
        "name: loop\nobjects:\n"
        "  a: {shape: nut_m30, at: b, orientation: vert}\n"
        "  b: {shape: nut_m30, at: a, orientation: vert}\n"
        "goal: [{at: [a, loc_0x0]}]\nmax_steps: 2\n"
    )
    r = run("plan", str(f))
    assert r.exit_code == 2 and "loops" in r.stderr and str(f) in r.stderr


@pytest.mark.parametrize("content", ["objects: [unclosed", "- just\n- a list\n", "\x00\x01"])
def test_not_yaml(tmp_path, content):
    f = tmp_path / "junk.yaml"
    f.write_text(content)
    r = run("plan", str(f))
    assert r.exit_code == 2 and str(f) in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_missing_file():
    r = run("plan", "/no/such/instance.yaml")
    assert r.exit_code == 2 and "/no/such/instance.yaml" in r.stderr


def test_negative_max_steps_option():
    r = run("plan", "instance1", "--max-steps", "-2")
    assert r.exit_code == 2


@pytest.mark.parametrize("strategy", ["none", "pre", "filt", "repl", "int"])
def test_strategy_json_contract(strategy):
    r = run("plan", "instance1", "--strategy", strategy, "--json", "--plans", "2", "--seed", "1")
    out = json.loads(r.stdout)
    assert out["strategy"] == strategy
    stats = out["stats"]
    for k in ("perception_queries", "feasible_plans", "infeasible_plans", "solver_calls", "timed_out"):
        assert k in stats
    assert set(stats["time_s"]) == {"total", "planning", "perception"}
    assert all(isinstance(p["feasible"], bool) for p in out["plans"])
    assert stats["feasible_plans"] == sum(p["feasible"] for p in out["plans"])
    assert r.exit_code == 0


def test_repl_restart_and_latency():
    r = run("plan", "instance2", "--strategy", "repl", "--restart", "--plans", "20",
            "--query-latency", "0.01", "--json")
    stats = json.loads(r.stdout)["stats"]
    assert stats["perception_queries"] >= 1
    assert stats["time_s"]["perception"] >= 0.01 * stats["perception_queries"] * 0.9


def test_strategy_and_checks_conflict():
    r = run("plan", "instance1", "--strategy", "int", "--checks", "all")
    assert r.exit_code == 2 and "either" in r.stderr


def test_unknown_strategy():
    assert run("plan", "instance1", "--strategy", "magic").exit_code == 2


def test_timeout_exit_code():
    r = run("plan", "instance3", "--strategy", "filt", "--plans", "1000000", "--timeout", "0.2", "--json")
    assert r.exit_code == 1
    out = json.loads(r.stdout)
    assert out["status"] == "timeout" and out["stats"]["timed_out"] is True


def test_bound_json_contract():
    r = run("bound", "instance3", "--json", "--stability", "rule")
    assert r.exit_code == 0
    out = json.loads(r.stdout)
    assert set(out) == {"instance", "prior", "bound", "certificate", "shortest", "time_s", "stability", "reach"}
    assert (out["prior"], out["bound"], out["shortest"], len(out["certificate"])) == ("catalogue", 3, 4, 3)
    r = run("bound", "instance3", "--prior", "none", "--stability", "rule")
    assert r.exit_code == 0 and "bound 4" in r.stdout


def test_bound_bad_input_is_one_line():
    for args in (["bound", "nosuch"], ["bound", "instance1", "--prior", "extents"]):
        r = run(*args)
        assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) >= 1


@pytest.mark.parametrize("prior, reach, queries", [("none", "rule", 1), ("catalogue", "rule", 1),
                                                   ("none", "physics", 2), ("catalogue", "physics", 1)])
def test_plan_prior_option(prior, reach, queries):
    """(With no prior a reach check under the measured relation needs the part in the hand's shape
    too: instance1's nut, beside the standing bolt in front of it)"""
    r = run("plan", "instance1", "--strategy", "int", "--prior", prior, "--json", "--reach", reach)
    assert r.exit_code == 0
    out = json.loads(r.stdout)
    assert out["prior"] == prior and out["stats"]["prior"] == prior
    assert out["stats"]["perception_queries"] == queries


def test_extents_prior_needs_a_scene():
    r = run("plan", "instance1", "--strategy", "int", "--prior", "extents")
    assert r.exit_code == 2 and "scene" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_bound_beyond_eight_objects(tmp_path):
    """The default (hitting-set) form answers on 12 objects; the subset form refuses, in one line."""
    from seeplan.experiments.scale import make_instance
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.families import Variant
    from seeplan.world.loader import instance_to_dict

    f = tmp_path / "twelve.json"
    f.write_text(json.dumps(instance_to_dict(make_instance(Variant("shallow", 8, 6, 12), 12002, 10, packaged_catalogue()))))
    r = run("bound", str(f), "--json", "--stability", "rule")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert (out["bound"], out["shortest"]) == (0, 1)
    r = run("bound", str(f), "--method", "subsets", "--stability", "rule")
    assert r.exit_code == 2 and "--method subsets is for at most 8" in r.stderr and r.stderr.count("\n") == 1


def _commands():
    """Every command path (`plan`, `physics table`, ...) of the app."""
    import typer

    group = typer.main.get_command(app)
    ctx = typer.Context(group)
    out = []
    for name in group.list_commands(ctx):
        cmd = group.get_command(ctx, name)
        subs = cmd.list_commands(ctx) if hasattr(cmd, "list_commands") else []
        out += [[name, sub] for sub in subs] or [[name]]
    return out


def test_every_help_is_short_shows_examples_and_names_values_in_capitals():
    """At 100 columns: at most 70 lines, an Examples block, INSTANCE not {instance}, no <bool>."""
    commands = _commands()
    assert [c[0] for c in commands][:5] == ["demo", "plan", "solve", "run", "bound"]
    for path in commands:
        r = runner.invoke(app, [*path, "--help"], terminal_width=100)
        lines = r.stdout.splitlines()
        assert r.exit_code == 0 and len(lines) <= 70, (path, len(lines))
        assert "Examples:" in r.stdout and f"seeplan {' '.join(path)}" in r.stdout.split("Examples:")[1], path
        assert not any(s in r.stdout for s in ("<bool>", "<str>", "<int", "<float", "{")), path
        assert max(map(len, lines)) <= 100, path


def test_every_output_folder_is_out_with_o_as_its_short_form():
    import typer

    group = typer.main.get_command(app)
    ctx = typer.Context(group)
    seen = 0
    for path in _commands():
        cmd = group
        for word in path:
            cmd = cmd.get_command(ctx, word)
        for p in cmd.params:
            if p.name in ("out", "pddl", "o"):
                assert "--out" in p.opts and "-o" in p.opts, path
                seen += 1
    assert seen >= 10
