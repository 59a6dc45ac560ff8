"""Where an FMU's log messages go: one process-wide sink per instance, filed by the
environment pointer each instance is given (FMI 2.0 componentEnvironment, FMI 3.0
instanceEnvironment).

fmpy's printf-formatting proxy keeps a single static pointer to "the" Python logger: with one
callback per instance, every message went to the newest instance's callback, and once that
instance was freed the next message from an older one called freed memory and crashed the
process. So each FMI version has one callback for the process (cosim/components/fmi2.py,
fmi3.py), and it files a message here by the instance's environment.
"""

from __future__ import annotations

import itertools

_SINKS: dict[int, list] = {}
_IDS = itertools.count(1)


def open_sink(messages: list) -> int:
    """A new environment id whose messages are appended to `messages` as (status, text)."""
    env = next(_IDS)
    _SINKS[env] = messages
    return env


def close_sink(env: int | None) -> None:
    _SINKS.pop(env, None)


def deliver(env, status, message) -> None:
    """File one message (the callbacks' common part)."""
    sink = _SINKS.get(env or 0)
    if sink is not None:
        sink.append((int(status), message.decode("utf-8", "replace") if message else ""))
