"""docs/python.md's worked example and the example notebook, run as written."""

from __future__ import annotations

import os
import pathlib
import re

import pytest

from conftest import REPO

GUIDE = REPO / "docs" / "python.md"
NOTEBOOK = REPO / "python" / "examples" / "climbing.ipynb"


def python_blocks(text: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_the_guide_runs_as_written(tmp_path, monkeypatch):
    blocks = python_blocks(GUIDE.read_text())
    assert len(blocks) >= 4
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(GUIDE), "exec"), namespace)
    for name in ["wall-3m-plan.json", "wall-3m.html", "wall-3m.svg", "wall-3m-height.svg"]:
        assert (tmp_path / name).stat().st_size > 0, name


def test_the_notebook_runs(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    assert all(not cell.get("outputs") for cell in notebook.cells if cell.cell_type == "code"), "commit it clean"
    client = nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    html = [o for c in notebook.cells for o in c.get("outputs", []) if "text/html" in o.get("data", {})]
    assert any("<iframe srcdoc=" in o["data"]["text/html"] for o in html), "the plan shows as the player"
    images = [o for c in notebook.cells for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert images, "the chassis height is plotted"
    assert os.path.exists(tmp_path / "climb.html")
