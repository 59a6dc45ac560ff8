"""What a long build says while it works: one line per FMU and platform, with the time it
took and the time since the build began.

Silent unless a caller asks (a library call prints nothing): the command line wraps each
command in `reporting(sys.stderr, "entry-cosim run")`, a notebook may do the same. The builds
(python_fmus/build.py, native/build.py) open a `step` for each thing they make; a step's
line is begun when it starts (so a slow one is seen working) and ended with its time.
"""

from __future__ import annotations

import contextlib
import time
from typing import TextIO

_sink: dict | None = None  # {"stream", "prefix", "t0"} while reporting


@contextlib.contextmanager
def reporting(stream: TextIO, prefix: str = "entry-cosim"):
    """Report the steps of the builds run inside this block on stream, each line starting
    with prefix (nested blocks: the outer one's stream and clock)."""
    global _sink
    outer = _sink
    if outer is None:
        _sink = {"stream": stream, "prefix": prefix, "t0": time.monotonic()}
    try:
        yield
    finally:
        _sink = outer


def active() -> bool:
    return _sink is not None


def _write(text: str) -> None:
    stream = _sink["stream"]
    try:
        stream.write(text)
        stream.flush()
    except (OSError, ValueError):  # a closed or broken stream costs the progress, not the build
        pass


def say(text: str) -> None:
    """One line, when reporting."""
    if _sink is not None:
        _write(f"{_sink['prefix']}: {text}\n")


@contextlib.contextmanager
def step(what: str):
    """`prefix: building WHAT ... 3.2 s (41 s in all)`: begun now, ended when the block ends
    (or `failed after 3.2 s`)."""
    if _sink is None:
        yield
        return
    _write(f"{_sink['prefix']}: building {what} ... ")
    start = time.monotonic()
    try:
        yield
    except BaseException:
        _write(f"failed after {time.monotonic() - start:.1f} s\n")
        raise
    now = time.monotonic()
    _write(f"{now - start:.1f} s ({now - _sink['t0']:.0f} s in all)\n")


__all__ = ["active", "reporting", "say", "step"]
