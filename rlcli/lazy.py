"""A registry whose entries live in modules that are imported on first use, so that a run pays
for the problem kind and the solver it uses, not for all of them."""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from typing import Generic, TypeVar

T = TypeVar("T")


class LazyRegistry(Mapping[str, T], Generic[T]):
    """name -> entry, where ``modules[name] = (module, attribute)`` inside ``package``."""

    def __init__(self, package: str, modules: dict[str, tuple[str, str]]):
        self.package = package
        self.modules = modules

    def __getitem__(self, name: str) -> T:
        module, attribute = self.modules[name]
        entry: T = getattr(importlib.import_module(f"{self.package}.{module}"), attribute)
        return entry

    def __iter__(self) -> Iterator[str]:
        return iter(self.modules)

    def __len__(self) -> int:
        return len(self.modules)
