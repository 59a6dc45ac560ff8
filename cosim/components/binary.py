"""An FMU's binary as the hot path calls it: its functions through ctypes.PyDLL, GIL kept.

A pythonfmu FMU takes the GIL straight back on every call, and in a process with other
threads (a Dask worker's event loop) handing it over seven times a step costs more than the
call. fmpy's own checked wrappers cost ~6 us a call, more than the call itself; these are
the bare functions, their status checked by the caller.
"""

from __future__ import annotations

import ctypes


def hot_functions(fmu, names: dict[str, str], typed: tuple[str, ...] = ()) -> dict:
    """{role: function} for names {role: FMI function name} of fmpy's loaded FMU, with
    fmpy's signatures: argument types set only for the roles in `typed` (they are called
    with Python floats), the others untyped and called with ctypes objects only (ctypes
    converts nothing then: 0.5 us a call instead of 1.2 us)."""
    lib = ctypes.PyDLL(fmu.dll._name, handle=fmu.dll._handle)
    # recent fmpy keeps its bound functions in _functions; older ones (0.3.20) set the
    # signatures on the library's own function objects.
    bound = getattr(fmu, "_functions", None)
    out = {}
    for role, name in names.items():
        src = bound[name] if bound is not None else getattr(fmu.dll, name)
        f = getattr(lib, name)
        if role in typed:
            f.argtypes = src.argtypes
        f.restype = src.restype
        out[role] = f
    return out


__all__ = ["hot_functions"]
