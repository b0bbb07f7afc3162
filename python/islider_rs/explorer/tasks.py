"""Work off the user-interface thread: :class:`Latest` runs a function in a
thread pool and hands its result back on the event loop, and when requests
come faster than it finishes (a slider being dragged) it runs only the
newest one waiting, so the page never queues stale work and never blocks.
"""

from __future__ import annotations

import asyncio
import concurrent.futures.thread as _futures_thread
import functools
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
        self._idle: asyncio.Future | None = None  # done when no request is left to run
        self.runs = 0  # how many times work ran (the tests count it)

    @property
    def busy(self) -> bool:
        """Whether a request is running or waiting."""
        return self._running or self._waiting is not None

    def submit(self, *args: Any) -> asyncio.Future:
        """Ask for ``work(*args)`` from the event loop's thread: when none
        runs, it goes to the pool now (not on the loop's next turn, after
        whatever else the loop has to do first); else it waits, replacing
        any request waiting. Returns a future done once no request is left
        to run."""
        loop = asyncio.get_running_loop()
        self._waiting = args
        if not self._running:
            self._running = True
            self._idle = loop.create_future()
            self._next(loop)
        assert self._idle is not None
        return self._idle

    async def request(self, *args: Any) -> None:
        """Ask for ``work(*args)``; returns once no request is left to run
        by this call (at once if another call is already running them)."""
        running = self._running
        idle = self.submit(*args)
        if not running:
            await idle

    def _next(self, loop: asyncio.AbstractEventLoop) -> None:
        """Start the request waiting."""
        todo, self._waiting = self._waiting, None
        assert todo is not None  # called with a request waiting
        try:
            fut = loop.run_in_executor(self._pool, self._work, *todo)
        except RuntimeError:
            if _shut_down(self._pool):  # the session has ended: nothing to show
                self._finish()
                return
            raise
        fut.add_done_callback(functools.partial(self._done, loop))

    def _done(self, loop: asyncio.AbstractEventLoop, fut: asyncio.Future) -> None:
        """(On the loop) show the result, then start the request waiting, if any."""
        ended = False
        try:
            try:
                result = fut.result()
            except Exception as exc:  # a bug, not bad input: say it, keep serving
                if isinstance(exc, RuntimeError) and _shut_down(self._pool):
                    ended = True  # the session has ended: nothing to show
                    return
                _LOG.exception("explorer: %s failed", getattr(self._work, "__name__", "work"))
                self._failed(f"internal error ({type(exc).__name__}: {exc})")
            else:
                self.runs += 1
                self._show(result)
        finally:
            if self._waiting is not None and not ended:
                self._next(loop)
            else:
                self._finish()

    def _finish(self) -> None:
        self._running = False
        idle, self._idle = self._idle, None
        if idle is not None and not idle.done():
            idle.set_result(None)
