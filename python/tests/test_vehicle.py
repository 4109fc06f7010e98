"""Vehicles: the paper's, from files and dicts, `with_set` as `--set`, and errors."""

import json

import pytest

import atv
from conftest import VEHICLES


def test_paper_is_the_fixture_file():
    paper = atv.Vehicle.paper()
    assert paper == atv.Vehicle.from_file(VEHICLES / "paper.json")
    assert paper.unit_count == 2
    assert paper.cylinder_count == 2
    low, high = paper.stroke_change_range_mm
    assert low == pytest.approx(-50.0, abs=1e-9)
    assert high == pytest.approx(50.0, abs=1e-9)


def test_from_file_takes_str_and_paths_and_longer_chains():
    three = atv.Vehicle.from_file(str(VEHICLES / "three-unit.json"))
    assert (three.unit_count, three.cylinder_count) == (3, 4)
    four = atv.Vehicle.from_file(VEHICLES / "four-unit.json")
    assert (four.unit_count, four.cylinder_count) == (4, 6)


def test_to_dict_is_the_vehicle_file_and_round_trips():
    with open(VEHICLES / "paper.json", encoding="utf-8") as file:
        on_disk = json.load(file)
    as_dict = atv.Vehicle.paper().to_dict()
    assert as_dict["units"][0]["mass_kg"] == on_disk["units"][0]["mass_kg"] == 450.0
    assert as_dict["units"][1]["suspension"]["torsion_stiffness_n_m_per_rad"] == 123.0
    assert atv.Vehicle.from_dict(as_dict) == atv.Vehicle.paper()
    assert json.loads(atv.Vehicle.paper().to_json()) == as_dict


def test_from_dict_edits_are_validated():
    data = atv.Vehicle.paper().to_dict()
    data["units"][1]["mass_kg"] = 540.0
    heavier = atv.Vehicle.from_dict(data)
    assert heavier.to_dict()["units"][1]["mass_kg"] == 540.0
    assert heavier != atv.Vehicle.paper()


def test_with_set_is_the_command_lines_set():
    paper = atv.Vehicle.paper()
    softer = paper.with_set("units[*].suspension.torsion_stiffness_n_m_per_rad", 61.5)
    stiffness = [u["suspension"]["torsion_stiffness_n_m_per_rad"] for u in softer.to_dict()["units"]]
    assert stiffness == [61.5, 61.5]
    assert paper.to_dict()["units"][0]["suspension"]["torsion_stiffness_n_m_per_rad"] == 123.0
    assert paper.with_set("units[0].mass_kg", 500).to_dict()["units"][0]["mass_kg"] == 500
    assert paper.with_set("units[0].name", "lead").to_dict()["units"][0]["name"] == "lead"
    # An optional actuator limit the file leaves out can be set, as with --set.
    limited = paper.with_set("joints[0].front_cylinder.max_speed_mm_s", 12)
    assert limited.to_dict()["joints"][0]["front_cylinder"]["max_speed_mm_s"] == 12


def test_invalid_value_lists_every_problem_with_its_path():
    with pytest.raises(atv.VehicleError) as raised:
        atv.Vehicle.paper().with_set("units[1].suspension.arm_length_mm", -130.5)
    assert raised.value.problems == [
        {
            "path": "units[1].suspension.arm_length_mm",
            "value": "-130.5",
            "expected": "must be > 0",
        }
    ]
    assert isinstance(raised.value, atv.AtvError)


def test_invalid_file_lists_several_problems():
    with pytest.raises(atv.VehicleError) as raised:
        atv.Vehicle.from_file(VEHICLES / "invalid" / "several-problems.json")
    paths = [p["path"] for p in raised.value.problems]
    assert len(paths) >= 2
    assert "units[0].mass_kg" in paths
    assert str(VEHICLES / "invalid" / "several-problems.json") in str(raised.value)


@pytest.mark.parametrize(
    "path, value, fragment",
    [
        ("units[0].mass", 500, "no field `mass`"),
        ("units[7].mass_kg", 500, "out of range"),
        ("units[0].mass_kg", "heavy", "takes a number"),
        ("units[0].suspension", 1, "group of fields"),
        ("units[0.mass_kg", 1, "unbalanced"),
    ],
)
def test_bad_overrides_name_the_path(path, value, fragment):
    with pytest.raises(atv.VehicleError) as raised:
        atv.Vehicle.paper().with_set(path, value)
    assert fragment in str(raised.value)
    assert raised.value.problems[0]["path"] == path


def test_with_set_refuses_values_no_field_takes():
    with pytest.raises(TypeError):
        atv.Vehicle.paper().with_set("units[0].mass_kg", True)
    with pytest.raises(TypeError):
        atv.Vehicle.paper().with_set("units[0].mass_kg", [1, 2])


def test_schema_errors_name_the_field():
    data = atv.Vehicle.paper().to_dict()
    data["units"][0]["colour"] = "green"
    with pytest.raises(atv.VehicleError) as raised:
        atv.Vehicle.from_dict(data)
    assert raised.value.problems[0]["path"] == "units[0].colour"
    assert "unknown field" in raised.value.problems[0]["expected"]
    del data["units"][0]["colour"]
    del data["units"][0]["mass_kg"]
    with pytest.raises(atv.VehicleError, match="mass_kg"):
        atv.Vehicle.from_dict(data)
    with pytest.raises(ValueError):
        data = atv.Vehicle.paper().to_dict()
        data["units"][0]["mass_kg"] = float("nan")
        atv.Vehicle.from_dict(data)


def test_unreadable_and_broken_files():
    with pytest.raises(FileNotFoundError):
        atv.Vehicle.from_file(VEHICLES / "no-such-vehicle.json")
    with pytest.raises(atv.VehicleError, match="line"):
        atv.Vehicle.from_file(VEHICLES / "invalid" / "truncated.json")
    with pytest.raises(atv.VehicleError, match="unknown field"):
        atv.Vehicle.from_file(VEHICLES / "invalid" / "unknown-field.json")
    with pytest.raises(atv.VehicleError):
        atv.Vehicle.from_json("[1, 2]")


def test_oversized_files_are_refused(tmp_path):
    huge = tmp_path / "huge.json"
    huge.write_text(" " * ((1 << 20) + 1))
    with pytest.raises(ValueError, match="larger than"):
        atv.Vehicle.from_file(huge)


def test_vehicles_pickle_as_their_file():
    import pickle

    heavier = atv.Vehicle.paper().with_set("units[0].mass_kg", 480)
    again = pickle.loads(pickle.dumps(heavier))
    assert again == heavier
    assert again.to_dict()["units"][0]["mass_kg"] == 480


def test_numpy_numbers_are_numbers():
    import numpy as np

    paper = atv.Vehicle.paper()
    assert paper.with_set("units[0].mass_kg", np.float64(480.5)).to_dict()["units"][0]["mass_kg"] == 480.5
    assert paper.with_set("units[0].mass_kg", np.int64(480)).to_dict()["units"][0]["mass_kg"] == 480
    assert paper.with_set("units[0].mass_kg", 480 + 0.1).to_dict()["units"][0]["mass_kg"] == 480 + 0.1
    data = paper.to_dict()
    data["units"][1]["mass_kg"] = np.float64(540.0)
    data["units"][1]["road_wheels_per_side"] = np.int64(6)
    assert atv.Vehicle.from_dict(data).to_dict()["units"][1]["mass_kg"] == 540.0
    data["units"][1]["mass_kg"] = object()
    with pytest.raises(TypeError, match="JSON serializable"):
        atv.Vehicle.from_dict(data)
