"""The campaign's draws against the recipe docs/results.md documents, written again here:
run i's dispersions come from numpy's default generator seeded with SeedSequence([seed, i])
(PCG64), drawn in the order listed; uniform: low + (high - low) u with u the generator's
next double; normal: mean + std z with z its next standard normal, redrawn until inside
the bounds. Compared exactly, so another recipe (another seed layout, another order,
another transform) fails."""

from __future__ import annotations

import numpy as np
import pytest
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.dispersions import TABLE_2, load_dispersions


def recipe(seed, i, dispersions):
    g = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, i])))
    out = {}
    for d in dispersions:
        if d.distribution == "uniform":
            out[d.variable] = d.low + (d.high - d.low) * g.random()
        elif d.std == 0:
            out[d.variable] = d.mean
        else:
            lo = -np.inf if d.low is None else d.low
            hi = np.inf if d.high is None else d.high
            while True:
                x = d.mean + d.std * g.standard_normal()
                if lo <= x <= hi:
                    out[d.variable] = x
                    break
    return out


@pytest.mark.parametrize("seed", [0, 1, 12345])
def test_table_2_draws_follow_the_documented_recipe(seed):
    config = CampaignConfig(runs=50, seed=seed)
    for i in (0, 1, 2, 7, 49, 999):
        got = config.draw(i)
        assert list(got) == [d.variable for d in TABLE_2]
        assert got == recipe(seed, i, TABLE_2), i


def test_table_2_bounds_and_first_draw_by_hand():
    """The first draw of seed 0, from the generator's doubles read here: mass_factor =
    0.95 + (1.05 - 0.95) u0, density_factor = 0.8 + (1.2 - 0.8) u1, ..."""
    g = np.random.Generator(np.random.PCG64(np.random.SeedSequence([0, 0])))
    u = [g.random() for _ in range(4)]
    want = [0.95 + (1.05 - 0.95) * u[0], 0.8 + (1.2 - 0.8) * u[1], 0.7 + (1.3 - 0.7) * u[2],
            0.7 + (1.3 - 0.7) * u[3]]
    assert list(CampaignConfig().draw(0).values()) == want


def test_normal_and_truncated_draws_and_the_order_listed(tmp_path):
    """A TOML file: a normal, a truncated normal with tight bounds (so that rejection
    happens), a fixed normal (std 0: takes no draw) and a uniform, in that order."""
    path = tmp_path / "d.toml"
    path.write_text("""
[[dispersion]]
variable = "plant.density_factor"
distribution = "normal"
mean = 1.0
std = 0.1

[[dispersion]]
variable = "plant.cd_factor"
distribution = "normal"
mean = 1.0
std = 0.2
low = 0.95
high = 1.05

[[dispersion]]
variable = "plant.cl_factor"
distribution = "normal"
mean = 1.1
std = 0.0

[[dispersion]]
variable = "plant.mass_factor"
distribution = "uniform"
low = 0.9
high = 1.1
""")
    ds = load_dispersions(path)
    assert [d.variable for d in ds] == ["plant.density_factor", "plant.cd_factor",
                                        "plant.cl_factor", "plant.mass_factor"]
    config = CampaignConfig(runs=40, seed=3, dispersions=ds)
    rejected = 0
    for i in range(40):
        got = config.draw(i)
        assert got == recipe(3, i, ds), i
        assert 0.95 <= got["plant.cd_factor"] <= 1.05 and got["plant.cl_factor"] == 1.1
        # how many normals the truncated one took: more than one for some runs
        g = np.random.Generator(np.random.PCG64(np.random.SeedSequence([3, i])))
        g.standard_normal()
        n = 1
        while not 0.95 <= 1.0 + 0.2 * g.standard_normal() <= 1.05:
            n += 1
        rejected += n > 1
    assert rejected > 10  # a bound of +-0.25 std keeps ~20 %: most runs redraw
