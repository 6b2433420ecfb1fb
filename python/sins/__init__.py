"""sins — strapdown inertial navigation simulation and error analysis.

The numerical work is done by the C++ core (``sins._core``); this package re-exports it with
numpy-friendly wrappers. Notation (frames, quaternion convention, units) is in the README.
"""
from __future__ import annotations

from . import _core
from ._core import *  # noqa: F401,F403  (names mirror the C++ ones)
from .sensors import corrupt, imu_params, parse_quantity, sensor_params  # noqa: F401  (datasheet units)
from .allan import model_adev, plot_allan, read_ieee_coefficients  # noqa: F401  (Allan deviation)
from .montecarlo import PAPER_TERMS, MonteCarloResult, monte_carlo  # noqa: F401
from .stats import rms_interval  # noqa: F401  (chi-square interval of an RMS)
from .budget import aided_covariance, covariance, error_budget  # noqa: F401  (linear covariance, budgets; aided)
from . import injection  # noqa: F401  (injection accuracy: orbit-element errors at cutoff)
from . import closed_loop  # noqa: F401  (the closed-loop ascent: guided on its own navigation, sins.closed_loop)
from . import calibration  # noqa: F401  (multi-position and rate-table calibration: sins.calibration)
from .calibration import calibrated  # noqa: F401  (the residual sensor set after a calibration plan)
from . import paper  # noqa: F401  (the main job: sins.paper.reproduce, python -m sins paper)
from . import study  # noqa: F401  (trade studies from one TOML file: python -m sins study)
from .trajectory import (  # noqa: F401
    launch_vehicle_params, launch_vehicle_trajectory, plot_trajectory, truth_base_frame, truth_gravity,
)
from .poses import (  # noqa: F401  (bring your own trajectory: poses, waypoints)
    read_poses, replay_initial_state, truth_from_poses, truth_from_waypoints, validation_report, write_imu_log,
)
from .replay import (  # noqa: F401  (recorded IMU logs on the rotating Earth)
    circle_log, compare_reference, read_imu_log, replay, stationary_alignment, write_imu_csv, write_reference_csv,
)

__version__ = getattr(_core, "__version__", "0.0.0")
__all__ = [n for n in dir(_core) if not n.startswith("_")] + [
    "PAPER_TERMS", "MonteCarloResult", "monte_carlo", "rms_interval", "aided_covariance",
    "truth_gravity", "truth_base_frame", "replay", "read_imu_log", "stationary_alignment", "compare_reference", "circle_log",
    "write_imu_csv", "write_reference_csv",
    "truth_from_poses", "truth_from_waypoints", "read_poses", "write_imu_log", "replay_initial_state",
    "validation_report", "calibrated",
]
