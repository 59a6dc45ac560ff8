"""A Result as a notebook uses it: indexed by column name ("time" included), a length, the
names, an array view and a DataFrame view (pandas only if installed). No FMU: a Result is
made from arrays, as the master's recorder makes it."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from entry_cosim.master.algorithm import Settings
from entry_cosim.master.result import Result


@pytest.fixture
def result():
    k = np.arange(5)
    time = 0.0 + k * 0.1
    return Result(time=time, columns={"plant.x": 2.0 * time, "controller.flag": k % 2},
                  settings=Settings(comm_step=0.1), ended_by="stop-time", steps=4)


def test_indexed_by_name_with_time_a_length_and_names(result):
    assert len(result) == 5 == result.steps + 1
    assert result.names == ["time", "plant.x", "controller.flag"] == list(result)
    assert result["time"] is result.time
    np.testing.assert_array_equal(result["plant.x"], 2.0 * result.time)
    assert "time" in result and "plant.x" in result and "plant.y" not in result
    assert result.final("time") == pytest.approx(0.4)
    with pytest.raises(KeyError, match="no recorded output 'plant.y'; have time, plant.x"):
        result["plant.y"]


def test_array_view(result):
    a = result.array()
    assert a.shape == (5, 3) and a.dtype == float
    np.testing.assert_array_equal(a[:, 0], result.time)
    np.testing.assert_array_equal(a[:, 2], [0, 1, 0, 1, 0])
    np.testing.assert_array_equal(np.asarray(result), a)
    np.testing.assert_array_equal(result.array(["plant.x"]), a[:, [1]])


def test_dataframe_view_needs_pandas_and_says_so(result, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if it were not installed
    with pytest.raises(ImportError, match=r"needs pandas \(pip install pandas\); "
                                          r"Result\.array\(\)"):
        result.to_pandas()


def test_dataframe_view(result):
    pandas = pytest.importorskip("pandas", reason="pandas is not installed here: the "
                                                  "DataFrame view is optional")
    df = result.to_pandas()
    assert isinstance(df, pandas.DataFrame)
    assert list(df.columns) == result.names and len(df) == len(result)
    np.testing.assert_array_equal(df.to_numpy(dtype=float), result.array())
