"""The native pair: EntryPlantC and DragGuidanceC (C, no Python inside) in place of the
pythonfmu FMUs, chosen with `--fmus native` (EntryExperiment.fmus = "native").

DragGuidanceC has the contract's names. EntryPlantC is built like a third-party plant (bank
input in degrees, ten outputs with other names), so the entry loop sees it through
`ContractView`: a component that shows the inner FMU under the contract's names and
converts by the mapping (FMU value = gain * contract value + offset), the same mapping that
`export-ssp` writes as LinearTransformations. The results then carry the contract's column
names (plant.velocity, plant.termination, ...) whichever pair flew.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

from .component import Component

FMU_SETS = ("python", "native")
NATIVE_PLANT = "EntryPlantC.fmu"
NATIVE_CONTROLLER = "DragGuidanceC.fmu"


def ensure_native_fmus(fmu_dir: str | Path, force: bool = False) -> list[Path]:
    """EntryPlantC.fmu and DragGuidanceC.fmu (FMI 2.0) in fmu_dir, FMI 3.0 in fmu_dir/fmi3,
    compiled when missing or stale."""
    from .fmu_src.native import ensure_all_native  # noqa: PLC0415

    return ensure_all_native(fmu_dir, force)[:2]


class ContractView(Component):
    """A component under the contract's names: inputs scaled gain * x + offset on the way
    in, outputs (y - offset) / gain on the way out. With scale_inputs=False the inputs are
    only renamed: the caller puts their (gain, offset) on the connections instead
    (`scaled_connections`), which costs the master nothing extra per step."""

    def __init__(self, inner, mapping, scale_inputs: bool = True):
        self.inner = inner
        self.scale_inputs = scale_inputs
        self.name = inner.name
        self._to_fmu = {c: m for c, m in mapping.variables.items()}
        back = {m.name: (c, m) for c, m in mapping.variables.items()}
        self.output_names = tuple(back.get(n, (n, None))[0] for n in inner.output_names)
        self.input_names = tuple(back.get(n, (n, None))[0] for n in inner.input_names)
        self._out_scale = [(i, back[n][1].gain, back[n][1].offset)
                           for i, n in enumerate(inner.output_names)
                           if n in back and not back[n][1].is_identity]
        self.variables = {back.get(n, (n, None))[0]: v
                          for n, v in getattr(inner, "variables", {}).items()}
        self.messages = getattr(inner, "messages", [])
        # the hot path: no wrapper where nothing is converted (one call less per FMI call)
        self.do_step = inner.do_step
        if not scale_inputs:
            self.input_handles = lambda names: self.inner.input_handles(
                [self._to_fmu[n].name if n in self._to_fmu else n for n in names])
            self.set_inputs = inner.set_inputs
        if not self._out_scale:
            self.get_outputs = inner.get_outputs
        self.path = getattr(inner, "path", None)
        self.model_description = getattr(inner, "model_description", None)

    def check_parameters(self, parameters: Mapping[str, object]) -> None:
        self.inner.check_parameters(parameters)

    def initialize(self, start_time: float, parameters: Mapping[str, object]) -> None:
        self.inner.initialize(start_time, parameters)

    def input_handles(self, names: Sequence[str]):
        mapped = [self._to_fmu.get(n) for n in names]
        fmu_names = [m.name if m else n for m, n in zip(mapped, names)]
        scales = [(m.gain, m.offset) if m else (1.0, 0.0) for m in mapped]
        identity = all(s == (1.0, 0.0) for s in scales) or not self.scale_inputs
        return self.inner.input_handles(fmu_names), None if identity else scales

    def set_inputs(self, handles, values: Sequence[float]) -> None:
        inner, scales = handles
        if scales is not None:
            values = [g * v + o for v, (g, o) in zip(values, scales)]
        self.inner.set_inputs(inner, values)

    def get_outputs(self) -> list[float]:
        out = self.inner.get_outputs()
        for i, g, o in self._out_scale:
            out[i] = (out[i] - o) / g
        return out

    def do_step(self, t: float, h: float) -> None:
        self.inner.do_step(t, h)

    def reset(self) -> None:
        self.inner.reset()

    def close(self) -> None:
        self.inner.close()


def plant_mapping_for(path):
    """native_mapping() if the FMU at path is EntryPlantC, else None."""
    from fmpy import read_model_description  # noqa: PLC0415

    from .fmu_src.native import native_mapping  # noqa: PLC0415

    try:
        name = read_model_description(str(path), validate=False).modelName
    except Exception:  # unreadable: the contract check says so
        return None
    return native_mapping() if name == "EntryPlantC" else None


def contract_view(component, scale_inputs: bool = True):
    """EntryPlantC under the contract's names; any other component as it is."""
    md = getattr(component, "model_description", None)
    if md is not None and md.modelName == "EntryPlantC":
        from .fmu_src.native import native_mapping  # noqa: PLC0415

        return ContractView(component, native_mapping(), scale_inputs)
    return component


def scaled_connections(connections, components):
    """The connections with each ContractView(scale_inputs=False) input's (gain, offset)
    composed onto the connection that feeds it."""
    from dataclasses import replace  # noqa: PLC0415

    views = {c.name: c for c in components if isinstance(c, ContractView)
             and not c.scale_inputs}
    out = []
    for conn in connections:
        view = views.get(conn.destination)
        m = view._to_fmu.get(conn.input) if view is not None else None
        if m is not None and not m.is_identity:
            conn = replace(conn, gain=m.gain * conn.gain, offset=m.gain * conn.offset + m.offset)
        out.append(conn)
    return out


__all__ = ["FMU_SETS", "ContractView", "contract_view", "ensure_native_fmus", "plant_mapping_for",
           "scaled_connections"]
