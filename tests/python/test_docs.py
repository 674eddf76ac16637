"""The examples of docs/python.md run, in order, in one namespace, so they cannot rot.

They run in a fresh directory holding `datasets` and `rules` (links to the shipped
ones), so that the files they write stay out of the source tree.
"""

import os
import re

from conftest import SOURCE_DIR

BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def test_examples_of_docs_python_md_run(tmp_path, monkeypatch):
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    blocks = BLOCK.findall(text)
    assert len(blocks) >= 5
    for name in ("datasets", "rules"):
        os.symlink(SOURCE_DIR / name, tmp_path / name)
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "docs_python_md"}
    for i, block in enumerate(blocks):
        exec(compile(block, f"docs/python.md example {i + 1}", "exec"), namespace)
