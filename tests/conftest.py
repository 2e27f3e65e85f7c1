from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

from hypothesis import settings

# Property tests draw their examples deterministically: the same examples on every run and
# in CI (the project's rule that every random choice takes a seed).
settings.register_profile("deterministic", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("deterministic")

#: the repository's root: tests name the files they read from here, never from the current directory
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _own_working_directory(tmp_path_factory, monkeypatch):
    """Every test runs in a fresh empty directory of its own: nothing it writes by a relative
    path lands in the checkout or in another test's way, and nothing in the directory pytest
    was started from (a plan.json of the README's commands, say) can be read by accident."""
    monkeypatch.chdir(tmp_path_factory.mktemp("cwd", numbered=True))
