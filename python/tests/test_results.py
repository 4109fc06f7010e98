"""Results: attitude, pressure, drive, capability and plan. Each `to_json()` must be the
`atv` binary's `--format json` output byte for byte (both come from the library's
records), and `to_dict()` that output parsed."""

import json

import pytest

import atv
from conftest import VEHICLES

THREE = str(VEHICLES / "three-unit.json")


def same_as_cli(result, cli, *args):
    out = cli(*args, "--format", "json")
    assert result.to_json() == out
    assert result.to_dict() == json.loads(out)


def test_attitude_is_the_command_lines(cli):
    a = atv.Vehicle.paper().attitude(stroke_change_mm=-26)
    same_as_cli(a, cli, "attitude", "--stroke-change-mm", "-26")
    # Attributes are the JSON's top-level keys.
    assert a.eta1_deg == a.to_dict()["eta1_deg"] == a["eta1_deg"]
    assert a.eta1_deg == pytest.approx(13.7723, abs=1e-4)
    assert a.stroke_changes_mm == [-26.0, -26.0]
    assert "eta1_deg" in dir(a) and "eta1_deg" in a.keys()
    assert len(a.units) == 2 and len(a.joints) == 1
    with pytest.raises(AttributeError):
        a.eta9_deg
    # to_dict() is a new dict each time: editing it changes nothing.
    a.to_dict()["eta1_deg"] = 0
    assert a.eta1_deg != 0


def test_attitude_stroke_arguments(cli):
    v = atv.Vehicle.paper()
    same_as_cli(
        v.attitude(front_stroke_change_mm=-20, rear_stroke_change_mm=10),
        cli, "attitude", "--front-stroke-change-mm", "-20", "--rear-stroke-change-mm", "10",
    )
    assert v.attitude(cylinder_stroke_changes_mm=[-20, 10]).to_json() == v.attitude(
        front_stroke_change_mm=-20, rear_stroke_change_mm=10
    ).to_json()
    assert v.attitude().stroke_changes_mm == [0.0, 0.0]
    with pytest.raises(ValueError, match="cylinder_stroke_changes_mm"):
        v.attitude(cylinder_stroke_changes_mm=[1, 2, 3])
    with pytest.raises(ValueError, match="not several"):
        v.attitude(stroke_change_mm=1, cylinder_stroke_changes_mm=[1, 2])
    with pytest.raises(ValueError, match="finite"):
        v.attitude(stroke_change_mm=float("inf"))


def test_three_unit_attitude(cli):
    three = atv.Vehicle.from_file(THREE)
    a = three.attitude(cylinder_stroke_changes_mm=[-20, -20, 10, 10])
    same_as_cli(a, cli, "attitude", "--vehicle", THREE,
                "--cylinder-stroke-changes-mm=-20,-20,10,10")
    assert len(a.units) == 3 and len(a.joints) == 2
    assert "eta1_deg" not in a  # the two-unit keys are for two units only
    with pytest.raises(ValueError, match="two-unit"):
        three.attitude(front_stroke_change_mm=1, rear_stroke_change_mm=1)


def test_solve_errors():
    v = atv.Vehicle.paper()
    with pytest.raises(atv.SolveError) as raised:
        v.attitude(stroke_change_mm=80)
    assert raised.value.kind == "stroke_out_of_range"
    assert "outside its range" in str(raised.value)
    assert isinstance(raised.value, atv.AtvError)


def test_pressure_is_the_command_lines(cli):
    p = atv.Vehicle.paper().pressure(stroke_change_mm=10)
    same_as_cli(p, cli, "pressure", "--stroke-change-mm", "10")
    laws = [d["model"] for d in p.units[0]["distributions"]]
    assert laws == ["linear", "quadratic"]
    linear = atv.Vehicle.paper().pressure(10, model="linear", points=11)
    same_as_cli(linear, cli, "pressure", "--stroke-change-mm", "10", "--model", "linear",
                "--points", "11")
    with pytest.raises(ValueError, match="model"):
        atv.Vehicle.paper().pressure(10, model="cubic")
    with pytest.raises(ValueError, match="points"):
        atv.Vehicle.paper().pressure(10, points=1)


def test_drive_is_the_command_lines(cli):
    v = atv.Vehicle.paper()
    same_as_cli(v.drive(eta1_deg=3), cli, "drive", "--eta1-deg", "3")
    same_as_cli(
        v.drive(2.0, 0.5, relative_pitch_deg=3, pressure="linear"),
        cli, "drive", "--speed-m-s", "2", "--accel-m-s2", "0.5", "--relative-pitch-deg", "3",
        "--pressure", "linear",
    )
    same_as_cli(v.drive(mode="locked"), cli, "drive", "--mode", "locked")
    same_as_cli(v.drive(mode="compliant"), cli, "drive", "--mode", "compliant")
    same_as_cli(v.drive(stroke_change_mm=-10), cli, "drive", "--stroke-change-mm", "-10")
    d = v.drive(eta1_deg=3)
    assert d.eta1_deg == pytest.approx(3.0, abs=1e-6)
    assert d.speed_m_s == 3.0
    with pytest.raises(ValueError, match="mode"):
        v.drive(mode="locked", eta1_deg=3)
    with pytest.raises(ValueError, match="not several"):
        v.drive(eta1_deg=3, relative_pitch_deg=3)
    with pytest.raises(atv.DriveError) as raised:
        v.drive(speed_m_s=-1)
    assert raised.value.kind == "bad_condition"


def test_drive_sweep_is_the_command_lines(cli):
    s = atv.Vehicle.paper().drive_sweep(-1, 1, 0.5, relative_pitch_deg=3)
    same_as_cli(s, cli, "drive", "--relative-pitch-deg", "3", "--accel-from", "-1",
                "--accel-to", "1", "--accel-step", "0.5")
    assert [row["accel_m_s2"] for row in s.rows] == [-1.0, -0.5, 0.0, 0.5, 1.0]


def test_capability_is_the_command_lines(cli):
    v = atv.Vehicle.paper()
    c = v.capability(wall_height_mm=400)
    same_as_cli(c, cli, "capability", "--wall-height-mm", "400")
    assert c.climbable_wall_height_mm == pytest.approx(592.81, abs=0.01)
    assert len(c.clearances) == len(c.phases) == 4
    same_as_cli(v.capability(step_mm=1), cli, "capability", "--step-mm", "1")
    with pytest.raises(atv.CapabilityError) as raised:
        v.capability(wall_height_mm=1000)
    assert raised.value.kind == "not_climbable"
    with pytest.raises(ValueError, match="step_mm"):
        v.capability(step_mm=0)


def test_plan_is_the_command_lines(cli):
    v = atv.Vehicle.paper()
    p = v.plan(wall_height_mm=400)
    same_as_cli(p, cli, "plan", "--wall-height-mm", "400")
    assert p.total_duration_s == pytest.approx(10.076, abs=5e-4)
    assert len(p.phases) == 5  # 2N + 1 for two units
    fastest = v.plan(wall_height_mm=400, fastest=True)
    same_as_cli(fastest, cli, "plan", "--wall-height-mm", "400", "--fastest")
    assert fastest.total_duration_s == pytest.approx(2.638, abs=5e-4)
    timed = v.plan(wall_height_mm=400, total_time_s=12)
    assert timed.total_duration_s == pytest.approx(12.0, abs=1e-6)


def test_plan_for_three_units(cli):
    three = atv.Vehicle.from_file(THREE)
    p = three.plan(wall_height_mm=300)
    same_as_cli(p, cli, "plan", "--vehicle", THREE, "--wall-height-mm", "300")
    assert len(p.phases) == 7


def test_plan_is_proved_by_its_replay():
    v = atv.Vehicle.paper()
    # As `atv plan`: a 450 mm wall's plan passes its key-state checks, but the rear unit
    # cannot pull itself up the face in the crossing simulation.
    with pytest.raises(ValueError, match="does not cross in its replay.*position 2970 mm.*traction"):
        v.plan(wall_height_mm=450)
    unproved = v.plan(wall_height_mm=450, prove=False)
    assert unproved.status == "pass"


def test_plan_errors():
    v = atv.Vehicle.paper()
    with pytest.raises(ValueError, match="total_time_s"):
        v.plan(total_time_s=6, fastest=True)
    with pytest.raises(ValueError, match="end_slopes"):
        v.plan(end_slopes="cubic")
    # Values the library's request setters refuse name the argument, in its unit.
    with pytest.raises(ValueError, match="speed_m_s: -1"):
        v.plan(speed_m_s=-1)
    with pytest.raises(ValueError, match="wall_height_mm: 0"):
        v.plan(wall_height_mm=0)
    with pytest.raises(ValueError, match="total_time_s"):
        v.plan(total_time_s=-2)
    with pytest.raises(ValueError, match="max_stroke_rate_mm_s"):
        v.plan(max_stroke_rate_mm_s=float("nan"))
    with pytest.raises(ValueError, match="sample_s"):
        v.plan(sample_s=1e-7)
    # What only the planner can tell is a PlanError with its kind.
    with pytest.raises(atv.PlanError) as raised:
        v.with_set("joints[*].front_cylinder.max_speed_mm_s", 12).plan(total_time_s=6)
    assert raised.value.kind == "too_short"
    assert "12.760 s" in str(raised.value)
    assert "joints[0].front_cylinder.max_speed_mm_s" in str(raised.value)


@pytest.mark.parametrize("path", [THREE, str(VEHICLES / "four-unit.json")])
def test_longer_chains_are_the_command_lines(cli, path):
    chain = atv.Vehicle.from_file(path)
    changes = [-10.0, 5.0] * (chain.cylinder_count // 2)
    flag = "--cylinder-stroke-changes-mm=" + ",".join(f"{c:g}" for c in changes)
    same_as_cli(chain.pressure(cylinder_stroke_changes_mm=changes), cli,
                "pressure", "--vehicle", path, flag)
    same_as_cli(chain.drive(cylinder_stroke_changes_mm=changes), cli,
                "drive", "--vehicle", path, flag)
    same_as_cli(chain.drive(relative_pitch_deg=2), cli,
                "drive", "--vehicle", path, "--relative-pitch-deg", "2")
    same_as_cli(chain.capability(), cli, "capability", "--vehicle", path)
    assert len(chain.attitude(cylinder_stroke_changes_mm=changes).units) == chain.unit_count


def test_crossing_is_the_command_lines(cli):
    terrains = VEHICLES.parent / "terrain"
    wall = str(terrains / "wall-400.json")
    c = atv.Vehicle.paper().cross(wall)
    same_as_cli(c, cli, "cross", "--terrain", wall)
    # At neutral the front unit climbs the wall, slides off its back edge, and the
    # link's hitch comes down on that edge.
    assert c.crosses is False
    assert c.failure["kind"] == "interference"
    assert c.failure["position_mm"] == pytest.approx(2605.0)
    assert "rear hitch" in c.failure["reason"]
    assert any(s["slides"] for s in c.samples)
    assert c.samples[0]["units"][1]["pitch_deg"] == pytest.approx(0.0, abs=1e-2)
    flat = atv.Vehicle.from_file(THREE).cross(str(terrains / "flat.json"), distance_mm=100)
    same_as_cli(
        flat, cli, "--vehicle", THREE, "cross", "--terrain", str(terrains / "flat.json"),
        "--distance-mm", "100",
    )
    assert flat.crosses and len(flat.samples) == 21
    with pytest.raises(ValueError, match="step_mm"):
        atv.Vehicle.paper().cross(wall, step_mm=6)
    with pytest.raises(ValueError, match="stroke_changes_mm"):
        atv.Vehicle.paper().cross(wall, stroke_changes_mm=[0.0])
    # Under the wall planner's schedule the paper vehicle crosses its 400 mm wall.
    planned = atv.Vehicle.paper().cross(wall, plan=True)
    same_as_cli(planned, cli, "cross", "--terrain", wall, "--plan")
    assert planned.crosses and planned.failure is None
    assert min(s["min_clearance_mm"] for s in planned.samples) >= 0.0
    with pytest.raises(ValueError, match="plan"):
        atv.Vehicle.paper().cross(str(terrains / "flat.json"), plan=True)


def test_obstacle_capability_is_the_command_lines(cli):
    v = atv.Vehicle.paper()
    found = v.obstacle_capability("trench", resolution_mm=2, max_mm=8)
    same_as_cli(
        found, cli, "capability", "--obstacle", "trench", "--resolution-mm", "2",
        "--max-mm", "8",
    )
    assert found.obstacle == "trench"
    assert found.depth_mm == 1000.0
    for side in ("with_pitch", "without_pitch"):
        assert {"width_mm", "first_failing_width_mm", "limiting_event", "schedule"} <= set(
            found[side]
        )
    # every_schedule is --every-schedule: each fixed stroke searched to its own answer.
    every = v.obstacle_capability("trench", resolution_mm=2, max_mm=8, every_schedule=True)
    same_as_cli(
        every, cli, "capability", "--obstacle", "trench", "--resolution-mm", "2",
        "--max-mm", "8", "--every-schedule",
    )
    assert all(c["outcome"] != "outdone" for c in every["with_pitch_candidates"])
    with pytest.raises(ValueError, match="kind"):
        v.obstacle_capability("moat")
    with pytest.raises(ValueError, match="width_mm"):
        v.obstacle_capability("trench", width_mm=300)
    with pytest.raises(ValueError, match="max_deg"):
        v.obstacle_capability("step-up", max_deg=10)
