import pytest

from nonprehensile.model import Params


@pytest.fixture(scope="session")
def p():
    return Params()
