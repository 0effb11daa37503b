"""Shared fixtures: cells are cached per configuration (building one takes ~20 ms, but tests
reuse them across modules)."""

from __future__ import annotations

import functools

import pytest

from screwbench import CellConfig, build_cell


@functools.cache
def cached_cell(config: CellConfig):
    return build_cell(config)


@pytest.fixture(scope="session")
def irb_cell():
    """The default cell: IRB 1200-5/0.9, paper's clearance-fit peg and hole."""
    return cached_cell(CellConfig())
