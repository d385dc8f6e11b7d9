"""Live reports of a run's certified bound: the first one and each improvement.

The estimators call :func:`report` each time a path passes the dense certificate with a
lower C(sigma) (Eq. 4): the anytime planners (:mod:`sfx.planning.anytime`), the sublevel
searches of Algo. 1 and 2 and the bottleneck refinement. Nothing happens unless a
reporter is installed with :func:`reporting`; the command line installs a
:class:`BoundLine`, which keeps one updating line on a terminal and writes log lines
otherwise (a cluster job's log, a pipe).
"""

from __future__ import annotations

import logging
import math
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import TextIO

log = logging.getLogger(__name__)

Reporter = Callable[[float, "int | None"], None]
_REPORTER: ContextVar[Reporter | None] = ContextVar("sfx_progress_reporter", default=None)


def report(bound: float, iterations: int | None = None) -> None:
    """A new certified bound (J, relative to E(x_init)) after ``iterations`` planner
    iterations; a no-op without a reporter."""
    fn = _REPORTER.get()
    if fn is not None and math.isfinite(bound):
        fn(float(bound), iterations)


@contextmanager
def reporting(reporter: Reporter | None) -> Iterator[None]:
    """Install ``reporter`` (None: none) for the code run inside the ``with`` block."""
    token = _REPORTER.set(reporter)
    try:
        yield
    finally:
        _REPORTER.reset(token)


class BoundLine:
    """Show a run's certified bound as it improves.

    On a terminal (``stream.isatty()``): one line, rewritten in place at most
    ``tty_interval_s`` apart, ended by :meth:`close`. Otherwise: an INFO log line for the
    first bound and then at most one every ``log_interval_s`` seconds (the latest
    improvement; BIT* improves hundreds of times a run), and the last bound on close.

    Parameters
    ----------
    label : what the run is (``hook[13 B] optimal/bitstar seed=0``).
    unit : of the bound (``J``).
    """

    def __init__(self, label: str, *, stream: TextIO | None = None, unit: str = "J",
                 tty_interval_s: float = 0.1, log_interval_s: float = 1.0) -> None:
        self.label, self.unit = label, unit
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = tty_interval_s if self.tty else log_interval_s
        self.t0 = time.perf_counter()
        self.best = math.inf
        self.iterations: int | None = None
        self.shown = math.inf
        self.last_shown = -math.inf
        self.improvements = 0
        self._width = 0

    def __call__(self, bound: float, iterations: int | None = None) -> None:
        if not bound < self.best:
            return
        first = not math.isfinite(self.best)
        self.best, self.iterations = bound, iterations
        self.improvements += 1
        now = time.perf_counter()
        if first or now - self.last_shown >= self.interval:
            self._show(now, first)

    def _text(self, now: float, first: bool) -> str:
        its = f", {self.iterations} iterations" if self.iterations is not None else ""
        what = "first certified bound" if first else "certified bound"
        return (f"{self.label}: {what} {self.best:.6g} {self.unit} after "
                f"{now - self.t0:.1f} s{its}")

    def _show(self, now: float, first: bool) -> None:
        self.shown, self.last_shown = self.best, now
        text = self._text(now, first)
        if self.tty:
            pad = max(0, self._width - len(text))
            self.stream.write("\r" + text + " " * pad)
            self.stream.flush()
            self._width = len(text)
        else:
            log.info("%s", text)

    def close(self) -> None:
        """Show the last bound if it was not shown, end the terminal line."""
        if math.isfinite(self.best) and self.best < self.shown:
            self._show(time.perf_counter(), False)
        if self.tty and self._width:
            self.stream.write("\n")
            self.stream.flush()
            self._width = 0
