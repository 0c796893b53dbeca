"""``rlcli export``: a result's policy as code that runs without rlcli — a numpy-only Python
module, a self-contained C99 header or an ONNX model — computing what ``rlcli simulate`` runs for that result
(``plan.py`` says exactly what, for each kind of policy). The result JSON stays the one source
of truth: ``simulate`` reads results, never exports."""

from __future__ import annotations

import builtins
import keyword
import re
from pathlib import Path

from ..errors import Issue, SpecError
from .plan import Plan, read_plan

FORMATS = ("python", "c", "onnx")
NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,39}")
# A name the code could not define: C's keywords (C23's too), what <math.h> and the program
# itself declare, Python's keywords and builtins, and the module's own globals.
RESERVED = frozenset({
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
    "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
    "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch",
    "typedef", "union", "unsigned", "void", "volatile", "while", "bool", "true", "false",
    "nullptr", "alignas", "alignof", "constexpr", "static_assert", "thread_local", "typeof",
    "main", "cosf", "sinf", "tanhf", "fmodf", "isfinite", "isnan", "isinf", "floor",
    "INFINITY", "NAN", "HUGE_VAL", "errno", "np", "numpy",
    *keyword.kwlist, *keyword.softkwlist, *dir(builtins),
    "STATES", "INPUTS", "ACTION_NAMES", "CHOICE", "PROBABILITIES", "K", "X_REF", "U_REF",
    "PERIOD", "LOW", "HIGH", "POINTS", "PERIODIC", "SPACING", "Q", "VALUES", "LAYERS",
    "NET_LOW", "NET_HIGH", "NET_ACTIONS", "ACTIONS", "INPUT_LOW", "INPUT_HIGH",
})


def export(result: Path, fmt: str, name: str = "policy") -> str | bytes:
    """The code of ``result``'s policy in ``fmt`` ("python", "c": text; "onnx": the model's
    bytes), its function (or graph) ``name``; a SpecError (exit 2) for a result without an
    exportable policy, a bad name, or onnx without the ``export`` extra."""
    from .. import __version__

    if fmt not in FORMATS:
        raise SpecError([Issue(("--format",), f"must be one of {', '.join(FORMATS)}")])
    if not NAME.fullmatch(name):
        raise SpecError([Issue(("--name",), "must be an identifier: a letter, then letters, "
                                            "digits or _ (at most 40)")])
    if name in RESERVED or "__" in name:
        raise SpecError([Issue(("--name",), "is a name C, <math.h>, Python or the exported "
                                            "code itself uses: choose another")])
    plan = read_plan(result)
    if fmt == "python":
        from . import python

        return python.render(plan, name, __version__)
    if fmt == "onnx":
        from . import onnx

        return onnx.render(plan, name, __version__)
    from . import c

    return c.render(plan, name, __version__)


__all__ = ["FORMATS", "Plan", "export", "read_plan"]
