"""Progress bars on standard error: the points of a sweep closed and analysed, and the files of
a long ``manip analyze``; rich draws them, and takes them away when the work is done.

The command line shows them only where standard error is a terminal (:mod:`manipcli.cli`);
:func:`manipcli.sweep_grid` with ``progress=True`` shows them wherever standard error goes.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager
from typing import Any


def _bar(unit: str) -> Any:
    """A transient rich progress display on standard error: a stage name, a bar, done/total,
    the rate in ``unit`` per second, the time elapsed and the time left."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("{task.description:>9}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[rate]}"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=True,
    )


def sweep_bars(total: int) -> tuple[AbstractContextManager[None], Callable[[int], None], Callable[[int], None]]:
    """Two bars for a sweep of ``total`` points, "closing" and "analysing", each with its rate
    in points per second and the time left; returns the display (a context manager: shown
    while it is entered) and the two ``step(k)`` functions (``k`` more points done)."""
    bar = _bar("points")
    closing = bar.add_task("closing", total=total, rate="")
    analysing = bar.add_task("analysing", total=total, rate="")

    def advance(task: Any) -> Callable[[int], None]:
        def step(k: int) -> None:
            bar.advance(task, k)
            speed = bar.tasks[task].speed
            bar.update(task, rate=f"{speed:,.0f} points/s" if speed else "")

        return step

    return shown_while(bar), advance(closing), advance(analysing)


def file_bar(
    total: int, first: str = "", delay: float = 1.0
) -> tuple[AbstractContextManager[None], Callable[[str], None]]:
    """A bar of ``total`` files for ``manip analyze``, drawn only once the work has lasted
    ``delay`` seconds (a quick run shows nothing), with the file being analysed (``first``,
    then each ``name``) beside it; returns the display and ``done(name)``, to call as each
    file is finished (``name``: the next one, or "" at the end)."""
    import threading

    bar = _bar("files")
    task = bar.add_task("analysing", total=total, rate=first)
    lock = threading.Lock()
    started = threading.Event()
    finished = threading.Event()

    def show_later() -> None:
        if not finished.wait(delay):
            with lock:
                if not finished.is_set():
                    bar.start()
                    started.set()

    @contextlib.contextmanager
    def shown() -> Iterator[None]:
        timer = threading.Thread(target=show_later, daemon=True)
        timer.start()
        try:
            yield
        finally:
            with lock:
                finished.set()
                if started.is_set():
                    with contextlib.suppress(OSError, ValueError):
                        bar.stop()
            timer.join()

    def done(name: str) -> None:
        bar.advance(task, 1)
        bar.update(task, rate=name)

    return shown(), done


def shown_while(bar: Any) -> AbstractContextManager[None]:
    """Show the rich progress ``bar`` during a ``with`` block; its removal fails quietly (a
    terminal gone, ``SIGHUP``, does not replace the error or the signal that ends the work)."""

    @contextlib.contextmanager
    def shown() -> Iterator[None]:
        bar.start()
        try:
            yield
        finally:
            with contextlib.suppress(OSError, ValueError):
                bar.stop()

    return shown()
