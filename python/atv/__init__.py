"""atv: pitch dynamics of articulated tracked vehicles, from Python.

The Rust library (the ``atv`` crate) wrapped with PyO3: vehicles from the paper, a file or
a dict, attitudes, sweeps as numpy columns, driving states, pressures, climbing
capability and wall-crossing plans. Every quantity carries its unit in its name, as on the
``atv`` command line (``stroke_change_mm``, ``eta1_deg``), and results' ``to_dict()``
keys are the command line's JSON keys.

>>> import atv
>>> v = atv.Vehicle.paper()
>>> s = v.sweep(step_mm=0.5)
>>> s["eta1_deg"].dtype
dtype('float64')
"""

from collections.abc import Mapping as _Mapping

import numpy as _numpy  # noqa: F401  (the extension builds numpy arrays: numpy must import first)

from ._atv import (
    Attitude,
    AtvError,
    Capability,
    CapabilityError,
    Crossing,
    Drive,
    DriveError,
    DriveSweep,
    ObstacleCapability,
    Plan,
    PlanError,
    Pressure,
    SolveError,
    Sweep,
    Vehicle,
    VehicleError,
)

_Mapping.register(Sweep)

__all__ = [
    "Attitude",
    "AtvError",
    "Capability",
    "CapabilityError",
    "Crossing",
    "Drive",
    "DriveError",
    "DriveSweep",
    "ObstacleCapability",
    "Plan",
    "PlanError",
    "Pressure",
    "SolveError",
    "Sweep",
    "Vehicle",
    "VehicleError",
]
