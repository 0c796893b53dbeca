"""Markers: ``learning`` (claims over many seeds, minutes) and ``slow`` (seconds or more each:
real subprocesses and signals, shipped examples that train, worker pools). Every learning test
is slow too, so ``python -m pytest -m "not slow"`` is the quick suite a developer runs between
edits (under 3 minutes on a 2-core machine); CI runs everything."""

from __future__ import annotations

import pytest


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.get_closest_marker("learning") is not None:
            item.add_marker(pytest.mark.slow)
