"""The README runs as written: its Python blocks, and every console block, in the order the
README gives them, in a scratch folder, each command's output compared with what it shows."""

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
TIME = re.compile(r"\d+(?:\.\d+)? s\b")  # timings differ from run to run; nothing else may


def test_readme_python_blocks_run(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)  # the block names examples/ as a user in the clone would
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    assert "solved" in capsys.readouterr().out


def console_examples(text: str) -> list[tuple[str, list[str]]]:
    """(command, the lines the README shows it printing) for every `$ ` line of every console block."""
    out: list[tuple[str, list[str]]] = []
    for block in re.findall(r"```console\n(.*?)```", text, flags=re.S):
        for line in block.splitlines():
            if line.startswith("$ "):
                out.append((line[2:], []))
            else:
                assert out, f"a console block starts without a command: {line!r}"
                out[-1][1].append(line)
    return out


def _same(shown: list[str], printed: list[str]) -> bool:
    return [TIME.sub("T s", x) for x in shown] == [TIME.sub("T s", x) for x in printed]


def test_console_examples_parse_the_way_a_reader_reads_them():
    ex = console_examples("```console\n$ a\n1\n\n2\n$ b && c\n```\ntext\n```console\n$ d\n```\n")
    assert ex == [("a", ["1", "", "2"]), ("b && c", []), ("d", [])]
    assert _same(["took 0.05 s", "3 moves"], ["took 12 s", "3 moves"])
    assert not _same(["3 moves"], ["4 moves"]) and not _same(["a"], ["a", "b"])


def _invoke(cmd: str) -> str:
    """What ``cmd`` (``seeplan …`` commands joined by ``&&``, a ``#`` comment allowed) prints, stdout
    and stderr interleaved as on a terminal; run in this process, as the script would run it."""
    import shlex

    from typer.testing import CliRunner

    from seeplan.cli import app

    printed = ""
    for step in cmd.split("#")[0].split("&&"):
        words = shlex.split(step)
        assert words[0] == "seeplan", f"not a seeplan command: {step!r}"
        r = CliRunner().invoke(app, words[1:], terminal_width=100)
        printed += r.output
        if r.exit_code != 0:
            break
    return printed


def test_every_readme_console_block_prints_what_it_shows(tmp_path, monkeypatch):
    """The quick start and every later block, top to bottom, in a scratch folder with examples/
    beside it, as a user in a fresh clone types them."""
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("COLUMNS", "100")
    examples = console_examples(README.read_text())
    assert len(examples) >= 10 and examples[0][0] == "seeplan plan instance3"
    for cmd, shown in examples:
        out = _invoke(cmd)
        printed = out.rstrip("\n").split("\n") if out else []
        assert _same(shown, printed), f"$ {cmd}\nREADME shows:\n" + "\n".join(shown) + "\nprinted:\n" + out


def test_the_quick_starts_first_command_runs_as_the_seeplan_script(tmp_path):
    """After `. .venv/bin/activate`, `seeplan` is the venv's script: the first quick-start command
    through it prints what the README shows."""
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "COLUMNS": "100", "PYTHONUNBUFFERED": "1"}  # stdout and stderr interleave as on a terminal
    cmd, shown = console_examples(README.read_text())[0]
    r = subprocess.run(["bash", "-c", cmd], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=300)
    assert r.returncode == 0 and _same(shown, r.stdout.rstrip("\n").split("\n")), r.stdout


def test_every_example_file_the_readme_names_is_shipped():
    text = README.read_text()
    named = set(re.findall(r"\bexamples/[\w./-]+\.(?:yaml|yml|json)", text))
    assert named and all((ROOT / n).is_file() for n in named), sorted(n for n in named if not (ROOT / n).is_file())
    links = re.findall(r"\]\(((?:docs|examples)/[^)#]+)", text)
    assert all((ROOT / link).exists() for link in links), [link for link in links if not (ROOT / link).exists()]
