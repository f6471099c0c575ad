"""The README's Python code blocks run, so they cannot rot."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    assert "solved" in capsys.readouterr().out


FAST = ("plan", "bound", "instances")  # the console examples checked here: quick, and without a scene


def _examples() -> list[tuple[str, list[str]]]:
    """(command, the lines the README shows it printing) for each fast `$ seeplan …` example."""
    out = []
    for block in re.findall(r"```console\n(.*?)```", README.read_text(), flags=re.S):
        lines = block.splitlines()
        for k, line in enumerate(lines):
            if not line.startswith("$ seeplan ") or "&&" in line or "|" in line:
                continue
            cmd = line[2:].split("  #")[0].strip()
            words = cmd.split()
            if words[1] not in FAST or "--json" in cmd or any(w.endswith((".yaml", ".json")) for w in words):
                continue  # slow, or needs a file the README makes elsewhere
            shown = []
            for nxt in lines[k + 1:]:
                if nxt.startswith("$ ") or not nxt.strip():
                    break
                shown.append(nxt)
            out.append((cmd, shown))
    return out


def _pattern(line: str) -> str:
    """A shown line as a regex: timings (``0.023 s``) may differ, nothing else may."""
    return re.sub(r"\d+\\\.\d+(?=\\ s)", lambda m: "[0-9.]+", re.escape(line))


def test_readme_console_examples_print_what_they_show():
    import shlex

    from typer.testing import CliRunner

    from seeplan.cli import app

    examples = _examples()
    assert len(examples) >= 5
    runner = CliRunner()
    for cmd, shown in examples:
        r = runner.invoke(app, shlex.split(cmd)[1:])
        printed = (r.stdout + r.stderr).splitlines()
        for line in shown:
            assert any(re.fullmatch(_pattern(line), p) for p in printed), (cmd, line, printed)
