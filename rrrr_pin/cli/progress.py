"""Progress on stderr for the commands that take more than a few seconds: a rich bar or spinner on a terminal.

Only when stderr is a terminal and the command's answers are not JSON on stdout (``--json`` flag);
otherwise nothing at all. rich is imported here, lazily, when a bar is shown: the CLI's start-up
and the library never import it. The bar is transient (it leaves no line behind).
"""

from __future__ import annotations

import sys

__all__ = ["Progress", "wanted"]


def wanted(args=None) -> bool:
    """Whether to show progress: stderr is a terminal and ``args.json`` is not the ``--json`` flag."""
    if args is not None and getattr(args, "json", None) is True:
        return False
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, ValueError, OSError):  # no stderr, or a closed one
        return False


class Progress:
    """A context manager: ``advance(n)`` and ``describe(text)`` update a bar of ``total`` (None: a spinner).

    With ``enabled`` False (:func:`wanted`) every method does nothing.
    """

    def __init__(self, description: str, total: float | None = None, *, enabled: bool) -> None:
        self.description, self.total, self.enabled = description, total, enabled
        self._bar = self._task = None

    def __enter__(self) -> Progress:
        if self.enabled:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, SpinnerColumn, TextColumn, TimeElapsedColumn
            from rich.progress import Progress as Bar

            columns = [SpinnerColumn(), TextColumn("{task.description}")]
            if self.total is not None:
                columns += [BarColumn(), MofNCompleteColumn()]
            self._bar = Bar(*columns, TimeElapsedColumn(), console=Console(file=sys.stderr), transient=True)
            self._bar.start()
            self._task = self._bar.add_task(self.description, total=self.total)
        return self

    def advance(self, n: float = 1) -> None:
        """Count ``n`` more units done."""
        if self._bar is not None:
            self._bar.advance(self._task, n)

    def describe(self, text: str) -> None:
        """Show ``text`` as what is being done."""
        if self._bar is not None:
            self._bar.update(self._task, description=text)

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None
