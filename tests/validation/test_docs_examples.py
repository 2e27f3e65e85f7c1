"""Every Python example in docs/model.md, docs/validation.md and docs/architecture.md runs as
written (docs/planning.md's pendulum has its own test in tests/planning/test_pendulum.py)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).parents[2] / "docs"
EXAMPLES = [(name, i, code) for name in ("model.md", "validation.md", "architecture.md")
            for i, code in enumerate(re.findall(r"```python\n(.*?)```", (DOCS / name).read_text(), re.S))]


def test_the_docs_have_examples():
    assert {name for name, _, _ in EXAMPLES} == {"model.md", "validation.md", "architecture.md"}


@pytest.mark.parametrize(("name", "index", "code"), EXAMPLES, ids=[f"{n}-{i}" for n, i, _ in EXAMPLES])
def test_doc_example_runs_as_written(name, index, code):
    exec(compile(code, f"docs/{name} example {index}", "exec"), {})  # noqa: S102 - our own docs
