"""Sweeps: numpy columns named as the command line's, checked against `atv sweep`."""

import json
import threading
import time

import numpy as np
import pytest

import atv
from conftest import VEHICLES


def cli_sweep(cli, *args):
    """`atv sweep --format jsonl ARGS` as a list of row dicts."""
    out = cli("sweep", "--format", "jsonl", *args)
    return [json.loads(line) for line in out.splitlines()]


def test_columns_are_float64_arrays_of_one_length():
    s = atv.Vehicle.paper().sweep(step_mm=0.5)
    assert s.row_count == 201
    assert s.failures == []
    for name in ("stroke_change_mm", "eta1_deg", "eta2_deg", "wall_height_mm"):
        column = s[name]
        assert isinstance(column, np.ndarray)
        assert column.dtype == np.float64
        assert column.shape == (201,)
        assert np.all(np.isfinite(column))
    assert s["stroke_change_mm"][0] == pytest.approx(-50.0)
    assert s["stroke_change_mm"][-1] == pytest.approx(50.0)
    assert np.all(np.diff(s["stroke_change_mm"]) > 0)


def test_values_are_the_command_lines(cli):
    s = atv.Vehicle.paper().sweep(step_mm=5)
    rows = cli_sweep(cli, "--step-mm", "5")
    assert s.row_count == len(rows) == 21
    for name in s:
        if name not in rows[0]:
            continue
        expected = np.array([row[name] for row in rows], dtype=np.float64)
        # Warm starts come from other neighbours (the library's chunks against the
        # command line's), so the last digits of the solve may differ.
        np.testing.assert_allclose(s[name], expected, rtol=1e-9, atol=1e-9, err_msg=name)
    # Real values: the front unit noses up by 26.87° at full retraction (Figure 13).
    assert s["eta1_deg"][0] == pytest.approx(26.8747, abs=1e-4)


def test_mapping_protocol():
    s = atv.Vehicle.paper().sweep(step_mm=10, from_mm=-20, to_mm=20)
    assert list(s) == s.keys()
    assert "eta1_deg" in s
    assert "eta9_deg" not in s
    assert len(s) == len(s.keys())
    assert s.get("eta9_deg") is None
    assert dict(s.items()).keys() == s.to_dict().keys()
    with pytest.raises(KeyError):
        s["eta9_deg"]
    np.testing.assert_array_equal(s["stroke_change_mm"], [-20, -10, 0, 10, 20])
    from collections.abc import Mapping

    assert isinstance(s, Mapping)


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    frame = atv.Vehicle.paper().sweep(step_mm=10).to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert frame.shape[0] == 11
    assert frame["eta1_deg"].dtype == np.float64


def test_three_units(cli):
    three = atv.Vehicle.from_file(VEHICLES / "three-unit.json")
    s = three.sweep(step_mm=10, from_mm=-20, to_mm=20)
    rows = cli_sweep(cli, "--vehicle", str(VEHICLES / "three-unit.json"), "--step-mm", "10",
                     "--from-mm", "-20", "--to-mm", "20")
    solved = [row for row in rows if row["status"] == "ok"]
    assert s.row_count == len(solved)
    assert len(s.failures) == len(rows) - len(solved)
    np.testing.assert_allclose(
        s["wall_height_mm"], [row["wall_height_mm"] for row in solved], rtol=1e-9
    )


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"step_mm": 0}, "step_mm"),
        ({"step_mm": -1}, "step_mm"),
        ({"step_mm": float("nan")}, "step_mm"),
        ({"step_mm": 1e-9}, "step_mm"),
        ({"from_mm": -60}, "from_mm"),
        ({"to_mm": 51}, "to_mm"),
        ({"from_mm": 10, "to_mm": -10}, "from_mm"),
    ],
)
def test_bad_arguments_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        atv.Vehicle.paper().sweep(**kwargs)


def test_the_gil_is_released_during_a_sweep():
    vehicle = atv.Vehicle.paper()
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    try:
        started = time.perf_counter()
        vehicle.sweep(step_mm=0.002)  # 50,001 points
        finished = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    during = [t for t in ticks if started < t < finished]
    # Holding the GIL for the whole sweep would let the other thread tick at most once.
    assert finished - started > 0.02
    assert len(during) >= 3
