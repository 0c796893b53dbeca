"""Reading a file that comes from whoever wrote the spec (a pull request): array files, result
policies, compare cache entries, comparison baselines. Such a file may be a device or a pipe
that never ends, far larger than anything rlcli wrote, or JSON nested deeper than the parser's
stack, so it is read no further than a bound and its bytes are never echoed."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path
from typing import Any, BinaryIO


def open_regular(path: Path) -> BinaryIO:
    """``path`` opened for reading in binary, if it is a regular file (OSError if not).
    Callers refuse what is not a regular file first, with their own words; one swapped for a
    pipe since is opened without waiting for a writer and refused here."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    f = os.fdopen(fd, "rb")
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        f.close()
        raise OSError(f"{path} is not a regular file")
    return f


def read_at_most(path: Path, limit: int) -> bytes | None:
    """The bytes of regular file ``path`` (``open_regular``) if it holds at most ``limit`` of
    them, else None; at most ``limit + 1`` bytes are read."""
    with open_regular(path) as f:
        raw = f.read(limit + 1)
    return raw if len(raw) <= limit else None


class Unreadable(Exception):
    """Why a file was not read, in words that follow its name ("is a directory"); ``missing``
    when there is no such file."""

    def __init__(self, reason: str, missing: bool = False):
        super().__init__(reason)
        self.reason, self.missing = reason, missing


def read_json(path: Path, limit: int) -> Any:
    """The JSON value in ``path``: a regular file of at most ``limit`` bytes of UTF-8 JSON.
    ``Unreadable`` says why not, without the file's bytes."""
    try:
        if not path.exists():
            raise Unreadable("does not exist", missing=True)
        if path.is_dir():
            raise Unreadable("is a directory")
        if not path.is_file():  # a device (/dev/zero) or a pipe: never read
            raise Unreadable("is not a regular file")
        raw = read_at_most(path, limit)
    except OSError as exc:
        raise Unreadable(f"cannot be read ({exc.strerror or type(exc).__name__})") from None
    if raw is None:
        raise Unreadable(f"is larger than {limit:,} bytes")
    try:
        return json.loads(raw.decode("utf-8"), parse_constant=_not_json, parse_int=_bounded_int)
    except (ValueError, RecursionError):  # also UnicodeDecodeError; RecursionError: too deep
        raise Unreadable("is not JSON, or is nested too deeply") from None


# rlcli writes strict JSON: no NaN or Infinity (Python's parser takes them), and no integer a
# float cannot hold (one of 400 digits overflows where it is read as a float).
MAX_INT_DIGITS = 30


def _not_json(constant: str) -> Any:
    raise ValueError("NaN and Infinity are not JSON")


def _bounded_int(text: str) -> int:
    if len(text) > MAX_INT_DIGITS:
        raise ValueError("an integer too long")
    return int(text)
