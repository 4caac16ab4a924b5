"""docs/tutorial.md's Python blocks run, in order, in one namespace."""
import os
import re
from pathlib import Path

TUTORIAL = Path(__file__).resolve().parent.parent / "docs" / "tutorial.md"


def test_tutorial_code_runs(tmp_path):
    blocks = re.findall(r"```python\n(.*?)```", TUTORIAL.read_text(), flags=re.S)
    assert len(blocks) >= 4
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        namespace = {}
        for block in blocks:
            exec(compile(block, str(TUTORIAL), "exec"), namespace)
    finally:
        os.chdir(cwd)
    assert (tmp_path / "sunflower_boundary.csv").exists()
