"""Fixtures shared by the test modules."""

from __future__ import annotations

import pytest
from bsds_fixture import BsdsFixture, make_bsds


@pytest.fixture
def bsds(tmp_path) -> BsdsFixture:
    """Three BSDS500-format images whose benchmark scores are known (see bsds_fixture)."""
    return make_bsds(tmp_path)
