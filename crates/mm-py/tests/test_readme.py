"""The Python snippet of the repository's README runs as written (from the repository root)."""

import os
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[3]


def test_readme_python_snippet_runs_and_matches_its_comments():
    text = (ROOT / "README.md").read_text()
    start = text.index("```python\n") + len("```python\n")
    code = text[start : text.index("```", start)]
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        env: dict = {}
        exec(compile(code, "README.md", "exec"), env)
    finally:
        os.chdir(cwd)
    assert env["tau"].shape == (6,) and np.all(np.isfinite(env["tau"]))
    r = env["r"]
    assert r.summary["status"] == "ok"
    assert len(r.trajectory["ee_err"]) == r.summary["steps"]
    assert len(env["sw"].rows) == 3 * 4
