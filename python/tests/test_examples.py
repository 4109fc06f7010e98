"""The example scripts run (the Figure 13 one only where matplotlib is installed)."""

import pathlib
import runpy
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def test_figure13_draws_a_png(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    out = tmp_path / "fig13.png"
    monkeypatch.setattr(sys, "argv", ["figure13.py", str(out)])
    runpy.run_path(str(EXAMPLES / "figure13.py"), run_name="__main__")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_readme_python_example_runs(capsys, monkeypatch):
    readme = (EXAMPLES.parents[1] / "README.md").read_text(encoding="utf-8")
    block = readme.split("```python\n", 1)[1].split("```", 1)[0]
    # As a reader runs it: from the repository root (its paths are the repository's).
    monkeypatch.chdir(EXAMPLES.parents[1])
    exec(compile(block, "README.md", "exec"), {})
    assert "units[1].suspension.arm_length_mm" in capsys.readouterr().out
