"""Every worked example in the package's docstrings runs and gives what it says."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import nonprehensile

MODULES = sorted(m.name for m in pkgutil.walk_packages(nonprehensile.__path__, "nonprehensile.")
                 if not m.name.endswith("__main__"))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    assert res.failed == 0


@pytest.mark.parametrize("name", MODULES)
def test_all_exports_exist(name):
    mod = importlib.import_module(name)
    for sym in getattr(mod, "__all__", ()):
        assert hasattr(mod, sym), sym
