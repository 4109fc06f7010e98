"""Type stubs of the extension module `atv._atv` (re-exported by `atv`)."""

import os
from collections.abc import Iterator
from typing import Any, TypedDict, TypeVar, overload

import numpy.typing as npt

_T = TypeVar("_T")

class Problem(TypedDict):
    """One problem of a vehicle: the field path, the value as written, what it must be."""

    path: str
    value: str
    expected: str

class SweepFailure(TypedDict):
    """A stroke of a sweep at which the vehicle has no attitude."""

    stroke_change_mm: float
    kind: str
    message: str

class AtvError(Exception):
    """Base class of every error the atv library raises."""

class VehicleError(AtvError):
    """A vehicle that cannot be read, changed or validated."""

    problems: list[Problem]

class SolveError(AtvError):
    """No static attitude at the strokes asked for."""

    kind: str
    """`stroke_out_of_range`, `no_equilibrium`, `cannot_stand` or `below_ground`."""
    stroke_changes_mm: list[float] | None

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
    def sweep(
        self,
        step_mm: float = 0.5,
        from_mm: float | None = None,
        to_mm: float | None = None,
    ) -> Sweep:
        """The attitude at every common stroke change, as numpy columns; GIL released."""
    def __eq__(self, other: object) -> bool: ...

class Sweep:
    """Column name (unit in the name, e.g. `eta1_deg`) to a numpy array, one value per
    solved stroke; `failures` lists the strokes without an attitude."""

    def __getitem__(self, name: str) -> npt.NDArray[Any]: ...
    def __len__(self) -> int: ...
    def __contains__(self, name: object) -> bool: ...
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
    def failures(self) -> list[SweepFailure]: ...
    def to_dict(self) -> dict[str, npt.NDArray[Any]]: ...
    def to_pandas(self) -> Any:
        """A pandas DataFrame of the columns (pandas must be installed)."""

__all__ = ["AtvError", "SolveError", "Sweep", "Vehicle", "VehicleError"]
