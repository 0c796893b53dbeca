"""rlcli: stochastic optimal control and reinforcement learning from YAML specs."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

if TYPE_CHECKING:
    from .result import Result

__all__ = ["Result", "__version__", "solve"]


def solve(spec: Any, **kwargs: Any) -> Result:
    """Solve a spec (a path, a mapping, or a ``rlcli.api.Loaded`` spec); see
    ``rlcli.api.solve``."""
    from .api import solve as _solve

    return _solve(spec, **kwargs)


def __getattr__(name: str) -> Any:
    if name == "Result":
        from .result import Result

        return Result
    raise AttributeError(name)
