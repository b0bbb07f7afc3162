"""The writer's lock of a store (a sweep's or a study's): ``<store>.lock``
beside it, held with an exclusive ``flock`` for as long as a run writes the
store (the kernel releases it when the process dies, even by SIGKILL, so a
lock is never stale), and holding the writer's PID so that a second writer
is told who has it. The lock is beside the store's real path
(:func:`~.errors.store_paths`): ``w.zarr``, ``w.zarr/`` and a symlink to it
take the one lock."""

from __future__ import annotations

import os

from .errors import io_errors


class StoreInUseError(ValueError):
    """Another process is writing this store (a ValueError)."""


class StoreLock:
    """An exclusive, non-blocking lock on ``<real path>.lock`` (``real``:
    the store's resolved path; ``shown``: the path its messages name):
    taken on construction (StoreInUseError naming the store, the lock file
    and the holder's PID if another process has it; a StoreIOError naming
    the lock file if it cannot be made), released by :meth:`release`
    (which also removes the lock file)."""

    def __init__(self, real: str, shown: str | None = None) -> None:
        with io_errors(shown or real, "create the lock", real + ".lock"):
            self._take(real, shown or real)

    def _take(self, real: str, path: str) -> None:
        import fcntl

        self.path = path
        self.lock_path = real + ".lock"
        os.makedirs(os.path.dirname(real) or ".", exist_ok=True)
        while True:
            fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _read_pid(fd)
                os.close(fd)
                who = f"PID {holder}" if holder else "another process"
                raise StoreInUseError(
                    f"{path} is in use by {who} (lock {self.lock_path}): another sweep or "
                    "study is writing it; wait for it to finish, stop it, or use another store"
                ) from None
            # the file may have been removed (and another made) by the
            # holder that released it meanwhile: lock the one at the path
            try:
                same = os.fstat(fd).st_ino == os.stat(self.lock_path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        os.fsync(fd)
        self.fd: int | None = fd

    def release(self) -> None:
        """Remove the lock file and release the lock (idempotent)."""
        if self.fd is None:
            return
        try:
            os.unlink(self.lock_path)
        except FileNotFoundError:
            pass
        os.close(self.fd)  # closing releases the flock
        self.fd = None


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
        return int(text) if text.isdigit() else None
    except OSError:
        return None
