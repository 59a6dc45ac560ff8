"""Accelerometer model: the drag and lift accelerations the guidance measures.

  measured = Q(true + bias + std * n_k),   Q(x) = q * round(x / q)  (no quantization: q = 0)

n_k is a standard normal number for sensor sample k = floor(t / sensor_period), one per
channel (drag, lift), held between sensor samples like a sampled sensor's output. It is a
pure function of (seed, channel, k): a counter-based generator (SplitMix64 hashing of the
counter, then Box-Muller), so the value at an instant does not depend on how often or in
which order the plant is asked, on its communication step, or on its internal steps.
"""

from __future__ import annotations

import math

_MASK = (1 << 64) - 1
DRAG, LIFT = 0, 1


def _splitmix64(x: int) -> int:
    x = (x + 0x9E3779B97F4A7C15) & _MASK
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK
    return x ^ (x >> 31)


def standard_normal(seed: int, channel: int, k: int) -> float:
    """The k-th standard normal number of a channel for a seed (Box-Muller on two hashed
    uniforms in (0, 1))."""
    h1 = _splitmix64((seed * 0x632BE59BD9B4E019 + channel * 0x8CB92BA72F3D8DD7 + k) & _MASK)
    h2 = _splitmix64(h1 ^ 0xD1B54A32D192ED03)
    u1 = ((h1 >> 11) + 0.5) / 9007199254740992.0  # 2**53
    u2 = ((h2 >> 11) + 0.5) / 9007199254740992.0
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


def sample_index(t: float, period: float) -> int:
    """Sensor sample k holding at time t (robust to t = k * period computed in floating point)."""
    return math.floor(t / period + 1e-9)


def measure(true: float, t: float, channel: int, std: float, bias: float, quantum: float,
            period: float, seed: int) -> float:
    """The measured value of one channel at time t."""
    x = true + bias
    if std > 0.0:
        x += std * standard_normal(seed, channel, sample_index(t, period))
    if quantum > 0.0:
        x = quantum * round(x / quantum)
    return x
