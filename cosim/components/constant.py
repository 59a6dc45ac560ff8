"""ConstantSource: a component with constant outputs and no inputs (a held command, such as the
floor flights' bank angle). The compiled exchange loop holds its outputs itself."""

from __future__ import annotations

from typing import Mapping, Sequence

from .component import Component


class ConstantSource(Component):
    """A component with constant outputs and no inputs (a held command)."""

    input_names: tuple[str, ...] = ()

    def __init__(self, name: str, outputs: Mapping[str, float]):
        self.name = name
        self.output_names = tuple(outputs)
        self._values = [float(v) for v in outputs.values()]

    def initialize(self, start_time, parameters) -> None:
        for key, value in dict(parameters).items():
            self._values[self.output_names.index(key)] = float(value)

    def input_handles(self, names: Sequence[str]):
        return None

    def set_inputs(self, handles, values) -> None:
        pass

    def get_outputs(self) -> list[float]:
        return list(self._values)

    def do_step(self, t: float, h: float) -> None:
        pass
