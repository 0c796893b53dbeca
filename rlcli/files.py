"""Reading a file that comes from whoever wrote the spec (a pull request): array files, result
policies, compare cache entries. Such a file may be a device or a pipe that never ends, or far
larger than anything rlcli wrote, so it is read no further than a bound."""

from __future__ import annotations

from pathlib import Path


def read_at_most(path: Path, limit: int) -> bytes | None:
    """The bytes of ``path`` if it holds at most ``limit`` of them, else None; at most
    ``limit + 1`` bytes are read. (Callers refuse what is not a regular file first.)"""
    with path.open("rb") as f:
        raw = f.read(limit + 1)
    return raw if len(raw) <= limit else None
