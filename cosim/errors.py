"""The project's exceptions. Each subclasses a builtin, so callers can catch either."""

from __future__ import annotations


class EntryCosimError(Exception):
    """Base of every error this project raises on purpose."""


class ConfigurationError(EntryCosimError, ValueError):
    """A user-supplied value, name or setting is wrong; the message names it."""


class FmuLoadError(EntryCosimError, OSError):
    """An FMU file is missing, unreadable or not what it must be; the message says which."""


class ComponentError(EntryCosimError, RuntimeError):
    """An FMI call on one component failed.

    component: the component's name; function: the FMI function; status: its fmi2Status;
    messages: what the FMU logged (status >= warning) around the failure.
    """

    def __init__(self, component: str, function: str, status: int, messages=()):
        self.component = component
        self.function = function
        self.status = status
        self.messages = tuple(messages)
        label = {1: "warning", 2: "discard", 3: "error", 4: "fatal"}.get(status, str(status))
        text = f"{component}: {function} returned {label}"
        if self.messages:
            text += "\n" + "\n".join(f"  {m}" for m in self.messages)
        super().__init__(text)


class CosimulationError(EntryCosimError, RuntimeError):
    """The co-simulation stopped because components failed; `errors` holds each one's error,
    `time` the communication point, and `partial` the result recorded up to it."""

    def __init__(self, time: float, errors, partial=None):
        self.time = time
        self.errors = tuple(errors)
        self.partial = partial
        lines = [f"co-simulation failed at t = {time:g} s:"] + [str(e) for e in self.errors]
        super().__init__("\n".join(lines))


class NonFiniteOutput(ComponentError):
    """An FMU gave a NaN or an infinite value as an output (with an OK status): the master
    stops the run where it read it, before the value reaches another component's input."""

    def __init__(self, component: str, fmu: str, output: str, value: float):
        self.output, self.value, self.fmu = output, value, fmu
        super().__init__(component, "get outputs", 3)
        where = f"{component} ({fmu})" if fmu else component
        self.args = (f"{where}: output {output} = {value!r}, not a finite number",)

    def __str__(self) -> str:
        return self.args[0]
