"""Type stubs of the extension module `atv._atv` (re-exported by `atv`)."""

import os
from collections.abc import Iterator, Sequence
from typing import Any, Literal, TypedDict, TypeVar, final, overload

import numpy.typing as npt

_T = TypeVar("_T")

class _Problem(TypedDict):
    """One problem of a vehicle: the field path, the value as written, what it must be."""

    path: str
    value: str
    expected: str

class _SweepFailure(TypedDict):
    """A stroke of a sweep at which the vehicle has no attitude."""

    stroke_change_mm: float
    kind: str
    message: str

class AtvError(Exception):
    """Base class of every error the atv library raises."""

class VehicleError(AtvError):
    """A vehicle that cannot be read, changed or validated."""

    problems: list[_Problem]

class SolveError(AtvError):
    """No static attitude at the strokes asked for."""

    kind: str
    """`stroke_out_of_range`, `no_equilibrium`, `cannot_stand` or `below_ground`."""
    stroke_changes_mm: list[float] | None

class DriveError(AtvError):
    """No driving state for the condition asked; a failed attitude raises SolveError."""

    kind: str

class CapabilityError(AtvError):
    """No climbing capability or clearance (e.g. kind `not_climbable`)."""

    kind: str

class PlanError(AtvError):
    """No wall-crossing plan for the request (e.g. kind `too_short`); request values out of
    range raise ValueError naming the argument."""

    kind: str

class _Record:
    """A result: the library's record, keys as the command line's JSON. Every top-level key
    is an attribute (`attitude.eta1_deg`) and an item (`attitude["eta1_deg"]`)."""

    def to_dict(self) -> dict[str, Any]:
        """The command line's JSON keys and values, as a new dict."""
    def to_json(self) -> str:
        """The command line's `--format json` output, byte for byte."""
    def keys(self) -> list[str]: ...
    def __getattr__(self, name: str, /) -> Any: ...
    def __getitem__(self, name: str, /) -> Any: ...
    def __contains__(self, name: object, /) -> bool: ...

@final
class Attitude(_Record):
    """A static attitude (`atv attitude`): units, wheels, joints; `eta1_deg`, … for two units."""

@final
class Pressure(_Record):
    """Track pressures at rest (`atv pressure`)."""

@final
class Drive(_Record):
    """A driving state (`atv drive`)."""

@final
class DriveSweep(_Record):
    """Driving states over accelerations (`atv drive --accel-from …`): `rows`, sign changes."""

@final
class Capability(_Record):
    """The climbable wall (`atv capability`): `climbable_wall_height_mm`, `phases`, `clearances`."""

@final
class Plan(_Record):
    """A wall-crossing plan (`atv plan`): `total_duration_s`, `phases`, `checks`, `trajectory`."""

@final
class Crossing(_Record):
    """A simulated crossing of a terrain (`atv cross`): `crosses`, `failure`, `drops_mm`,
    `samples` (each with `slides`)."""

@final
class ObstacleCapability(_Record):
    """The largest obstacle of a kind the crossing simulation crosses (`atv capability
    --obstacle`): `obstacle`, `with_pitch`, `without_pitch`, `with_pitch_candidates`."""

_ObstacleKind = Literal["step-up", "step-down", "trench", "slope", "stairs", "wall"]

_PressureLaw = Literal["linear", "quadratic"]

@final
class Vehicle:
    """A validated vehicle: a chain of tracked units joined by pitch joints."""

    @staticmethod
    def paper() -> Vehicle:
        """The paper's vehicle (Li et al., Biomimetics 2026, Tables 3-4)."""
    @staticmethod
    def from_file(path: str | os.PathLike[str]) -> Vehicle:
        """Reads and validates a vehicle file (JSON)."""
    @staticmethod
    def from_json(text: str) -> Vehicle:
        """Reads and validates vehicle-file text (JSON)."""
    @staticmethod
    def from_dict(data: dict[str, Any]) -> Vehicle:
        """Validates a vehicle file held as a dict (as `to_dict` returns it)."""
    def to_dict(self) -> dict[str, Any]:
        """The vehicle file, file units in field names (`units[0]["mass_kg"]`)."""
    def to_json(self) -> str:
        """The vehicle file as JSON text."""
    def with_set(self, path: str, value: float | int | str) -> Vehicle:
        """A copy with one field changed, as `--set PATH=VALUE` (`[*]` for every element)."""
    @property
    def unit_count(self) -> int: ...
    @property
    def cylinder_count(self) -> int: ...
    @property
    def stroke_change_range_mm(self) -> tuple[float, float]:
        """(full retraction, full extension) every cylinder takes, mm."""
    def attitude(
        self,
        stroke_change_mm: float | None = None,
        *,
        cylinder_stroke_changes_mm: Sequence[float] | None = None,
        front_stroke_change_mm: float | None = None,
        rear_stroke_change_mm: float | None = None,
    ) -> Attitude:
        """The static attitude at the strokes given (none: 0 mm); raises SolveError."""
    def pressure(
        self,
        stroke_change_mm: float | None = None,
        *,
        cylinder_stroke_changes_mm: Sequence[float] | None = None,
        front_stroke_change_mm: float | None = None,
        rear_stroke_change_mm: float | None = None,
        model: Literal["linear", "quadratic", "both"] = "both",
        points: int = 201,
    ) -> Pressure:
        """Track-ground pressure under each unit at rest."""
    def drive(
        self,
        speed_m_s: float = 3.0,
        accel_m_s2: float = 0.0,
        *,
        mode: Literal["active", "locked", "compliant"] = "active",
        stroke_change_mm: float | None = None,
        cylinder_stroke_changes_mm: Sequence[float] | None = None,
        front_stroke_change_mm: float | None = None,
        rear_stroke_change_mm: float | None = None,
        eta1_deg: float | None = None,
        relative_pitch_deg: float | None = None,
        pressure: _PressureLaw = "quadratic",
    ) -> Drive:
        """The driving state; active mode takes strokes, eta1_deg or relative_pitch_deg."""
    def drive_sweep(
        self,
        accel_from_m_s2: float,
        accel_to_m_s2: float,
        accel_step_m_s2: float,
        *,
        speed_m_s: float = 3.0,
        mode: Literal["active", "locked", "compliant"] = "active",
        stroke_change_mm: float | None = None,
        cylinder_stroke_changes_mm: Sequence[float] | None = None,
        front_stroke_change_mm: float | None = None,
        rear_stroke_change_mm: float | None = None,
        eta1_deg: float | None = None,
        relative_pitch_deg: float | None = None,
        pressure: _PressureLaw = "quadratic",
    ) -> DriveSweep:
        """Driving states over accelerations; GIL released."""
    def capability(
        self, wall_height_mm: float | None = None, *, step_mm: float = 0.5
    ) -> Capability:
        """The highest climbable wall; with wall_height_mm, each phase's clearance."""
    def obstacle_capability(
        self,
        kind: _ObstacleKind,
        *,
        width_mm: float | None = None,
        depth_mm: float | None = None,
        run_mm: float | None = None,
        count: int | None = None,
        length_mm: float | None = None,
        max_mm: float | None = None,
        max_deg: float | None = None,
        resolution_mm: float | None = None,
        resolution_deg: float | None = None,
        every_schedule: bool = False,
    ) -> ObstacleCapability:
        """The largest obstacle of `kind` crossed, with and without pitch; GIL released."""
    def plan(
        self,
        wall_height_mm: float = 400.0,
        *,
        wall_width_mm: float = 100.0,
        start_distance_mm: float = 1000.0,
        speed_m_s: float = 0.5,
        recovery_s: float = 1.0,
        sample_s: float = 0.01,
        end_slopes: Literal["pchip", "zero"] = "pchip",
        max_stroke_rate_mm_s: float | None = None,
        max_sprocket_accel_rad_s2: float | None = None,
        pressure: _PressureLaw = "quadratic",
        total_time_s: float | None = None,
        fastest: bool = False,
        prove: bool = True,
    ) -> Plan:
        """A wall-crossing plan (the paper's case by default), proved by its replay unless
        `prove=False` (ValueError naming the failing instant); GIL released."""
    def cross(
        self,
        terrain: str | os.PathLike[str],
        *,
        stroke_changes_mm: Sequence[float] | None = None,
        start_mm: float = 0.0,
        speed_m_s: float = 0.5,
        step_mm: float = 5.0,
        distance_mm: float | None = None,
        edge_friction: float | None = None,
        plan: bool = False,
    ) -> Crossing:
        """A simulated crossing of a terrain file, strokes held fixed or (`plan=True`) the
        wall planner's for its highest stretch; GIL released."""
    def sweep(
        self,
        step_mm: float = 0.5,
        from_mm: float | None = None,
        to_mm: float | None = None,
        *,
        compact: bool = False,
    ) -> Sweep:
        """The attitude at every common stroke change, as numpy columns (float64 for
        quantities, int64 for counts, str for wheel states); GIL released."""
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...

@final
class Sweep:
    """Column name (unit in the name, e.g. `eta1_deg`) to a numpy array, one value per
    solved stroke; `failures` lists the strokes without an attitude."""

    def __getitem__(self, name: str, /) -> npt.NDArray[Any]: ...
    def __len__(self) -> int: ...
    def __contains__(self, name: object, /) -> bool: ...
    def __iter__(self) -> Iterator[str]: ...
    def keys(self) -> list[str]: ...
    def values(self) -> list[npt.NDArray[Any]]: ...
    def items(self) -> list[tuple[str, npt.NDArray[Any]]]: ...
    @overload
    def get(self, name: str) -> npt.NDArray[Any] | None: ...
    @overload
    def get(self, name: str, default: _T) -> npt.NDArray[Any] | _T: ...
    @property
    def row_count(self) -> int: ...
    @property
    def failures(self) -> list[_SweepFailure]: ...
    def to_dict(self) -> dict[str, npt.NDArray[Any]]: ...
    def to_pandas(self) -> Any:
        """A pandas DataFrame of the columns (pandas must be installed)."""

__all__ = [
    "Attitude",
    "AtvError",
    "Capability",
    "CapabilityError",
    "Drive",
    "DriveError",
    "DriveSweep",
    "Plan",
    "PlanError",
    "Pressure",
    "SolveError",
    "Sweep",
    "Vehicle",
    "VehicleError",
]
