"""``rlcli export``: a result's policy as code that runs without rlcli — a numpy-only Python
module or a self-contained C99 header — computing what ``rlcli simulate`` runs for that result
(``plan.py`` says exactly what, for each kind of policy). The result JSON stays the one source
of truth: ``simulate`` reads results, never exports."""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import Issue, SpecError
from .plan import Plan, read_plan

FORMATS = ("python", "c")
SUFFIXES = {"python": ".py", "c": ".h"}
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,62}")


def export(result: Path, fmt: str, name: str = "policy") -> str:
    """The code of ``result``'s policy in ``fmt`` ("python" or "c"), its function ``name``;
    a SpecError (exit 2) for a result without an exportable policy or a bad name."""
    from .. import __version__

    if fmt not in FORMATS:
        raise SpecError([Issue(("--format",), f"must be one of {', '.join(FORMATS)}")])
    if not NAME.fullmatch(name):
        raise SpecError([Issue(("--name",), "must be an identifier: a letter or _, then "
                                            "letters, digits or _ (at most 63)")])
    plan = read_plan(result)
    if fmt == "python":
        from . import python

        return python.render(plan, name, __version__)
    from . import c

    return c.render(plan, name, __version__)


__all__ = ["FORMATS", "SUFFIXES", "Plan", "export", "read_plan"]
