"""What the master sees of a simulator: the Component interface, and the names of kinds and
interfaces every wing speaks.

Call order for one run (the master keeps to it; an implementation may rely on it):

  initialize(start_time, parameters)   set parameters, enter and exit initialization
  watch(stops)                         the run's stops this component locates itself (or not)
  repeat:  set_inputs(...) / get_outputs()   any number, at the current time
           do_step(t, h)                      advance from t to t + h; returns None, or
                                              the time reached when the simulator asks to
                                              end the simulation (FMI terminateSimulation)
  reset()                              back to the state before initialize (next run)
  close()                              free everything (once, at the end)

Outputs are addressed by position in `output_names`: every output variable's columns
(cosim/components/variables.py: the name of a scalar, name[1], name[2], ... of an array), Real
then Integer then Boolean (the project's own kinds, in that order, as always), then every other
type in modelDescription order, recorded as that module says (floats; Int64/UInt64 as ints;
String and Binary as text); a Clock output is not exchanged and named in
`skipped_outputs`. Inputs of every type by the handles that input_handles() returns.

The FMU implementation: cosim/components/fmu.py (one class, given its FMI version and its
interface as parts); a constant source: cosim/components/constant.py.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Mapping, Sequence


class Component(ABC):
    """A simulator with named inputs and outputs, stepped in time by the master."""

    name: str
    output_names: tuple[str, ...]
    input_names: tuple[str, ...]
    # "terminate" (it asked to end the simulation) or "watch" (a stop it located), else None
    stopped_by: str | None = None

    @abstractmethod
    def initialize(self, start_time: float, parameters: Mapping[str, object]) -> None: ...

    @abstractmethod
    def input_handles(self, names: Sequence[str]): ...

    @abstractmethod
    def set_inputs(self, handles, values: Sequence[float]) -> None: ...

    @abstractmethod
    def get_outputs(self) -> list[float]: ...

    @abstractmethod
    def do_step(self, t: float, h: float) -> float | None:
        """Advance from t to t + h. None, or the time its state reached when it asks to end
        the simulation there (FMI's terminateSimulation): the master then ends the run at
        the next communication point, stepping it no more."""

    def watch(self, stops: Sequence[tuple[str, object]]) -> None:
        """The master's stops on this component's outputs for the next run, (output name,
        test(value) -> bool) pairs. A component that locates them inside its step (a Model
        Exchange FMU, whose states the master integrates) keeps them; the others are stopped
        by the master at communication points, and ignore them."""

    def reset(self) -> None:
        pass

    def close(self) -> None:
        pass


# FMI 3.0 type -> the FMI 2.0 kind the project's tables and checks speak
KINDS = {"Float64": "Real", "Float32": "Real", "Int32": "Integer", "Int64": "Integer",
         "Int16": "Integer", "Int8": "Integer", "UInt32": "Integer", "UInt64": "Integer",
         "UInt16": "Integer", "UInt8": "Integer"}


def kind(var_type: str) -> str:
    """Real | Integer | Boolean | String | ... for a variable type of FMI 2.0 or 3.0."""
    return KINDS.get(var_type, var_type)


# Which interface of an FMU the master runs (open_component's interface=, cosim/components/factory.py):
# auto is co-simulation where the FMU has it, else model exchange.
INTERFACES = ("auto", "co-simulation", "model-exchange")

__all__ = ["Component", "INTERFACES", "KINDS", "kind"]
