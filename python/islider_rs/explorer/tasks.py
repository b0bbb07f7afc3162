"""Work off the user-interface thread: :class:`Latest` runs a function in a
thread pool and hands its result back on the event loop, and when requests
come faster than it finishes (a slider being dragged) it runs only the
newest one waiting, so the page never queues stale work and never blocks.
"""

from __future__ import annotations

import asyncio
import concurrent.futures.thread as _futures_thread
import logging
from collections.abc import Callable
from concurrent.futures import Executor
from typing import Any

_LOG = logging.getLogger("islider_rs.explorer")


def _shut_down(pool: Executor) -> bool:
    """Whether ``pool`` takes no more work (its session ended, or the
    interpreter is exiting)."""
    return bool(getattr(pool, "_shutdown", False) or getattr(_futures_thread, "_shutdown", False))


class Latest:
    """Run ``work(*args)`` in ``pool`` and call ``show(result)`` on the
    event loop; a request made while one runs replaces any waiting one.

    ``failed(message)`` is called (on the loop) if ``work`` raises: the
    page says so in one line and the server logs the error (no traceback
    reaches the user, and the app goes on).
    """

    def __init__(
        self,
        pool: Executor,
        work: Callable[..., Any],
        show: Callable[[Any], None],
        failed: Callable[[str], None],
    ) -> None:
        self._pool = pool
        self._work = work
        self._show = show
        self._failed = failed
        self._waiting: tuple | None = None
        self._running = False
        self.runs = 0  # how many times work ran (the tests count it)

    @property
    def busy(self) -> bool:
        """Whether a request is running or waiting."""
        return self._running or self._waiting is not None

    async def request(self, *args: Any) -> None:
        """Ask for ``work(*args)``; returns once no request is left to run
        by this call (at once if another call is already running them)."""
        self._waiting = args
        if self._running:
            return
        self._running = True
        loop = asyncio.get_running_loop()
        try:
            while self._waiting is not None:
                todo, self._waiting = self._waiting, None
                try:
                    result = await loop.run_in_executor(self._pool, self._work, *todo)
                except Exception as exc:  # a bug, not bad input: say it, keep serving
                    if isinstance(exc, RuntimeError) and _shut_down(self._pool):
                        return  # the session has ended: nothing to show
                    _LOG.exception("explorer: %s failed", getattr(self._work, "__name__", "work"))
                    self._failed(f"internal error ({type(exc).__name__}: {exc})")
                else:
                    self.runs += 1
                    self._show(result)
        finally:
            self._running = False
