"""Progress display on stderr: tqdm bars with a total, rate and remaining time.

The computing layers (``aero``, ``turbines``) know nothing of tqdm: they call a plain
``progress(done, total)`` callable after each unit of work; :func:`bar` makes one from a tqdm
bar, or a silent one for ``--quiet``.
"""
from __future__ import annotations

import sys
from collections.abc import Callable

from tqdm import tqdm

Progress = Callable[[float, float], None]
_FORMAT = "{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} {unit} [{elapsed}<{remaining}]"
_FORMAT_TIME = "{desc}: {percentage:3.0f}%|{bar}| t = {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]"


class Bar:
    """A tqdm bar driven by ``progress(done, total)`` calls (absolute, not increments).

    ``unit`` names what is counted ("point", "speed", "s" of simulated time, ...). The bar
    closes itself when ``done`` reaches ``total``; use it as a context manager to close it on
    an error too.
    """

    def __init__(self, desc: str, unit: str = "it", quiet: bool = False):
        self.desc, self.unit, self.quiet = desc, unit, quiet
        self._bar: tqdm | None = None

    def __call__(self, done: float, total: float) -> None:
        if self.quiet:
            return
        if self._bar is None:
            self._bar = tqdm(total=total, desc=self.desc, unit=self.unit, file=sys.stderr,
                             dynamic_ncols=True, mininterval=0.5, leave=True,
                             bar_format=_FORMAT_TIME if self.unit == "s" else _FORMAT)
        self._bar.total = total
        self._bar.update(min(done, total) - self._bar.n)     # redraws at most every 0.5 s
        if done >= total:
            self.close()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Bar:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def say(quiet: bool = False) -> Callable[[str], None]:
    """A message printer on stderr (one line a message), silent with ``quiet``."""
    if quiet:
        return lambda msg: None
    return lambda msg: print(msg, file=sys.stderr, flush=True)
