"""Packaging facts that a fresh install depends on."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _lower_bounds() -> dict[str, str]:
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    deps = meta["dependencies"] + meta["optional-dependencies"]["test"]
    out = {}
    for dep in deps:
        m = re.match(r"^([A-Za-z0-9_.-]+)(\[[^\]]*\])?\s*(.*)$", dep)
        name, spec = m.group(1).lower(), m.group(3)
        low = re.search(r">=\s*([0-9][^,\s]*)", spec)
        assert low, f"{dep}: every dependency needs a lower bound"
        out[name] = low.group(1)
    return out


def _version_key(v: str):
    return tuple(int(x) for x in re.findall(r"\d+", v))


def test_oldest_versions_file_pins_every_lower_bound():
    """.ci/oldest-versions.txt (the constraints of the oldest-versions run) pins each
    dependency at the lower bound pyproject.toml states; dask[distributed] pins both."""
    pins = {}
    for line in (ROOT / ".ci" / "oldest-versions.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, _, version = line.partition("==")
            pins[name.strip().lower()] = version.strip()
    bounds = _lower_bounds()
    for name, low in bounds.items():
        assert name in pins, f"{name} has no pin in .ci/oldest-versions.txt"
        assert _version_key(pins[name]) == _version_key(low) + (0,) * (
            len(_version_key(pins[name])) - len(_version_key(low))), (name, pins[name], low)
    assert pins["distributed"] == pins["dask"]
    assert set(pins) == set(bounds) | {"distributed"}
