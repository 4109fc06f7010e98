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
    for name in s:
        column = s[name]
        assert isinstance(column, np.ndarray)
        assert column.shape == (201,)
        # Quantities carry their unit in their name and are float64; counts are int64,
        # wheel states words.
        if name.endswith(("_mm", "_deg", "_n", "_n_m")):
            assert column.dtype == np.float64, name
            assert np.all(np.isfinite(column)), name
        elif name.endswith("_state"):
            assert column.dtype.kind == "U", name
        else:
            assert column.dtype == np.int64, name
    assert s["unit1_wheel1_state"][0] in ("free", "spring", "stop")
    assert s["stroke_change_mm"][0] == pytest.approx(-50.0)
    assert s["stroke_change_mm"][-1] == pytest.approx(50.0)
    assert np.all(np.diff(s["stroke_change_mm"]) > 0)


def test_columns_are_the_command_lines(cli):
    s = atv.Vehicle.paper().sweep(step_mm=5)
    rows = cli_sweep(cli, "--step-mm", "5")
    assert s.row_count == len(rows) == 21
    # Every column but status (every row here is solved; failures are listed apart).
    assert s.keys() == [name for name in rows[0] if name != "status"]
    for name in s:
        values = [row[name] for row in rows]
        if isinstance(values[0], str):
            assert s[name].tolist() == values, name
            continue
        if isinstance(values[0], int) and not name.endswith(("_n", "_mm", "_deg", "_n_m")):
            assert s[name].dtype == np.int64, name
        # Warm starts come from other neighbours (the library's chunks against the
        # command line's), so the last digits of the solve may differ.
        np.testing.assert_allclose(s[name], np.array(values, dtype=np.float64),
                                   rtol=1e-9, atol=1e-9, err_msg=name)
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


def test_compact_leaves_out_the_wheels():
    full = atv.Vehicle.paper().sweep(step_mm=25)
    compact = atv.Vehicle.paper().sweep(step_mm=25, compact=True)
    assert "unit1_wheel1_load_n" in full and "unit1_wheel1_load_n" not in compact
    assert set(compact.keys()) < set(full.keys())


def test_three_units(cli):
    three = atv.Vehicle.from_file(VEHICLES / "three-unit.json")
    s = three.sweep(step_mm=10, from_mm=-20, to_mm=20)
    rows = cli_sweep(cli, "--vehicle", str(VEHICLES / "three-unit.json"), "--step-mm", "10",
                     "--from-mm", "-20", "--to-mm", "20")
    solved = [row for row in rows if row["status"] == "ok"]
    assert s.row_count == len(solved)
    assert len(s.failures) == len(rows) - len(solved)
    assert "joint2_eta_a1_deg" in s and "eta1_deg" not in s
    for name in ("wall_height_mm", "unit3_pitch_deg", "joint2_force_z_n"):
        np.testing.assert_allclose(s[name], [row[name] for row in solved], rtol=1e-9)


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
