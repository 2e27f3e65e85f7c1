import doctest
import importlib

import pytest

MODULES = ["params", "state", "geometry", "dynamics", "modes", "guards", "impacts", "graph"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(f"nonprehensile.model.{name}")
    res = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0


@pytest.mark.parametrize("name", MODULES)
def test_all_exports_exist(name):
    mod = importlib.import_module(f"nonprehensile.model.{name}")
    for sym in mod.__all__:
        assert hasattr(mod, sym), sym
