"""The co-simulation interface part of an FMU component: the FMU steps itself.

cosim/components/fmu.py's FmuComponent is given this part (the default) or the Model
Exchange one (cosim/components/model_exchange.py); the FMI version part (fmi2.py / fmi3.py)
knows how a step is called and how the FMU says it ends the simulation.
"""

from __future__ import annotations


class CoSimulation:
    """The FMU's own doStep between communication points."""

    name = "co-simulation"
    model_exchange = False
    tolerance = None  # the FMU keeps its own (setupExperiment / enterInitializationMode)
    stopped_by = None

    def attach(self, component) -> None:
        """Bind to the component once its instance exists: do_step is the version's call."""
        fmi = component.fmi
        raw = fmi.hot_functions(component.fmu, ("do_step",))["do_step"]
        self.do_step = fmi.co_simulation_step(component, raw)

    def instance_sized(self) -> None:
        """The structural parameters were set (nothing here depends on them)."""

    def initialized(self, start_time: float) -> None:
        """After exitInitializationMode: the instance is in step mode."""

    def watch(self, stops) -> None:
        """The master stops a co-simulation FMU at communication points: nothing to keep."""

    def input_handles(self, handles, elements):
        return handles

    def set_inputs(self, component, handles, values) -> None:
        """Inputs of any type (the general path): set now."""
        component.set_any_inputs(handles, values)


__all__ = ["CoSimulation"]
