"""The per-chunk checksums of a store: one small file a chunk,
``<store>/.islider_checks/<chunk key>``, holding a SHA-256 of each of the
chunk's stored variables (``name digest`` lines, so that a mismatch names
the variable whose chunk changed); written last, atomically, it is the
chunk's commit."""

from __future__ import annotations

import glob
import hashlib
import os
from collections.abc import Mapping, Sequence

import numpy as np

from .layouts import RESULTS

# in the store's directory (zarr ignores a directory without .zarray/.zgroup)
CHECKS_DIR = ".islider_checks"


def values_digest(values: np.ndarray) -> str:
    """The SHA-256 of a chunk's values of one variable, as stored."""
    return hashlib.sha256(np.ascontiguousarray(values).tobytes()).hexdigest()


def digest_text(digests: Mapping[str, str], names: Sequence[str] = RESULTS) -> str:
    """The checksum file's text from the digests of a chunk's variables."""
    return "\n".join(f"{name} {digests.get(name, '-')}" for name in names)


def digest(res: Mapping[str, np.ndarray], names: Sequence[str] = RESULTS) -> str:
    """The checksum file's text for a chunk's stored values of ``names``."""
    return digest_text({n: values_digest(res[n]) for n in names}, names)


def changed(got: str, want: str) -> list[str]:
    """The variables whose digests in ``got`` differ from (or are missing
    in) the checksum file's text ``want``."""
    have = dict(line.split(" ", 1) for line in got.splitlines())
    old = dict(ln.split(" ", 1) for ln in want.splitlines() if " " in ln)
    return [n for n in have if old.get(n) != have[n]]


def read(path: str) -> str | None:
    """A checksum file's text, None if it is missing or not text."""
    try:
        with open(path, encoding="ascii") as f:
            return f.read().strip()
    except (FileNotFoundError, UnicodeDecodeError):
        return None


def write(path: str, text: str) -> None:
    """Write a checksum file atomically (beside it, then renamed): the commit."""
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="ascii") as f:
        f.write(text)
    os.replace(tmp, path)


def remove_unfinished(store: str) -> None:
    """Remove the checksums a killed writer had not yet renamed into place."""
    for tmp in glob.glob(os.path.join(glob.escape(store), CHECKS_DIR, "*.tmp-*")):
        os.unlink(tmp)
