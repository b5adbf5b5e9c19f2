"""docs/python_example.md: its code blocks run as they are, in order, from a copy of the repository's layout."""

import os
import re

import pytest

from conftest import ROOT

pytest.importorskip("arviz")
pytest.importorskip("matplotlib")


def test_the_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "docs" / "python_example.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 4
    (tmp_path / "data").symlink_to(ROOT / "data")
    monkeypatch.chdir(tmp_path)
    scope = {}
    for block in blocks:
        exec(compile(block, "python_example.md", "exec"), scope)
    out = tmp_path / "out" / "python_example"
    for png in ("b744_polar.png", "b744_trace.png", "b744_pair.png"):
        assert (out / png).stat().st_size > 1000
    table = scope["table"]
    assert sorted(table["typecode"]) == ["A319", "B738", "B744", "B77W"]
    assert (out / "fit" / "drag_polar_table.csv").exists()
    assert os.path.exists(out / "fit" / "B744" / "summary.json")
