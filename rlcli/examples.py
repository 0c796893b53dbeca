"""The example specs shipped with rlcli (``specs/`` in a checkout, ``rlcli/examples`` in a wheel)."""

from __future__ import annotations

from pathlib import Path

from .errors import SpecError, did_you_mean


def examples_dir() -> Path:
    """The installed ``rlcli/examples``, or a checkout's ``specs/`` (editable installs)."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "examples", here.parent / "specs"):
        if candidate.is_dir():
            return candidate
    raise SpecError("no example specs found in this installation")


def list_examples() -> list[tuple[str, str]]:
    """(name, the spec's description, shortened to a line) of every example."""
    import yaml

    out = []
    for path in sorted(examples_dir().glob("*.yaml")):
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        text = " ".join(str(data.get("description") or "").split())
        out.append((path.stem, text if len(text) <= 90 else text[:89].rstrip() + "…"))
    return out


def example_files(name: str) -> list[Path]:
    """The array files an example reads (``{file: ...}``), which ship beside it as
    ``<name>_*.npz|npy|csv``; empty for most examples."""
    from .arrays import SUFFIXES

    stem = name.removesuffix(".yaml")
    return sorted(p for p in examples_dir().glob(f"{stem}_*") if p.suffix in SUFFIXES)


def example_text(name: str) -> str:
    path = examples_dir() / f"{name.removesuffix('.yaml')}.yaml"
    if not path.is_file():
        names = [n for n, _ in list_examples()]
        raise SpecError(
            f"no example named '{name}'{did_you_mean(name, names)}; `rlcli examples` lists them"
        )
    return path.read_text(encoding="utf-8")
