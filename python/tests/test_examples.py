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
