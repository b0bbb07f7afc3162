"""How a store is named and how its failures are told: a store's identity
is its resolved real path (one lock, one store, however the path is
spelt: ``w.zarr``, ``w.zarr/``, a symlink), while messages name it as the
caller wrote it; an operating-system error at the store's boundary (a
read-only directory, a full disk) becomes one line naming the file, the
cause and the fix; a damaged store is refused naming what is damaged."""

from __future__ import annotations

import errno
import os
from collections.abc import Iterator
from contextlib import contextmanager


class StoreIOError(OSError):
    """A store's file could not be written or read (an OSError whose
    message names the file, the cause and the fix; ``errno`` and
    ``filename`` are the operating system's error's)."""

    def __str__(self) -> str:  # the message, not OSError's "[Errno n] ..."
        return str(self.args[0]) if self.args else ""


class StoreDamagedError(ValueError):
    """A store's data, coordinates or metadata differ from their checksums,
    or cannot be verified (a ValueError naming the damaged files)."""


def store_paths(path: str | os.PathLike) -> tuple[str, str]:
    """(the path as the caller wrote it, without a trailing slash; the
    store's identity, its resolved real path)."""
    shown = os.fspath(path)
    if not isinstance(shown, str):
        raise TypeError(f"store must be a str or os.PathLike path, not {type(path).__name__}")
    if shown.strip() == "":
        raise ValueError("store must name a directory, not ''")
    stripped = shown.rstrip("/" + os.sep) or shown  # "/" stays "/"
    return stripped, os.path.realpath(stripped)


_FIXES = {
    errno.ENOSPC: "the disk is full: free space, then rerun (finished chunks are kept)",
    errno.EDQUOT: "the disk quota is exhausted: free space, then rerun",
    errno.EACCES: "permission denied: give a store in a directory you can write",
    errno.EPERM: "not permitted: give a store in a directory you can write",
    errno.EROFS: "a read-only file system: give a store on a writable one",
}


def describe(exc: OSError, shown: str, doing: str, file: str | None = None) -> StoreIOError:
    """A one-line StoreIOError for ``exc``, raised while ``doing`` (e.g.
    "write") ``file`` (default: the file the error names, else the store)."""
    where = file or (os.fspath(exc.filename) if exc.filename else shown)
    cause = exc.strerror or str(exc) or type(exc).__name__
    fix = _FIXES.get(exc.errno) if exc.errno is not None and doing != "read" else None
    text = f"{shown}: cannot {doing} {where}: {fix or cause}"
    if fix and exc.strerror and exc.strerror.lower() not in fix.lower():
        text += f" ({exc.strerror})"
    err = StoreIOError(text)
    err.errno = exc.errno
    err.filename = where
    return err


@contextmanager
def io_errors(shown: str, doing: str = "write", file: str | None = None) -> Iterator[None]:
    """Turn an OSError inside into :func:`describe`'s StoreIOError (one
    that is already a StoreIOError passes through)."""
    try:
        yield
    except StoreIOError:
        raise
    except OSError as exc:
        raise describe(exc, shown, doing, file) from None
