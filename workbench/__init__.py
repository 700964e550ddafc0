"""Analyses of the workbench: what we ask of a vehicle model (and of any controller on it).

Every analysis returns a result object (arrays, numbers, units in the field
names) with ``.to_dict()``; none draws — see :mod:`workbench.plotting`.
"""
from .certified_bound import CertifiedBound, largest_certified
from .certify import Certificate, certify
from .compare import Comparison, compare
from .curving import SteadyCurving, closed_form_lmo, steady_curving
from .effort import ActuatorEffort, actuator_rms
from .family import as_model
from .maps import StabilityMap, stability_map
from .margins import (
    LoopMargins,
    MultiLoopDiskMargin,
    broken_loop,
    loop_margins,
    multiloop_disk_margin,
)
from .modes import Mode, modes
from .power import ControlPower, control_power
from .ride import AccelerationPSD, RideIndices, acceleration_psd, rail_psd, ride_indices
from .ride_goals import RideGoal, load_ride_goal
from .robustness import RobustnessResult, robustness
from .rootlocus import RootLocus, root_locus, siso_loop, track_branches
from .scoring import Scorecard, score
from .stability import CriticalSpeeds, critical_speeds, least_damped, spectral_abscissa
from .summary import DesignSummary, design_summary
from .tracking import TrackingError, rms_tracking_error

__all__ = [
    "AccelerationPSD", "ActuatorEffort", "Certificate", "CertifiedBound", "Comparison", "ControlPower",
    "CriticalSpeeds", "DesignSummary", "LoopMargins", "Mode", "MultiLoopDiskMargin", "RideGoal", "RideIndices",
    "RobustnessResult", "RootLocus", "Scorecard", "StabilityMap", "SteadyCurving", "TrackingError",
    "acceleration_psd", "actuator_rms", "as_model", "broken_loop", "certify", "closed_form_lmo", "compare",
    "control_power", "critical_speeds", "design_summary", "largest_certified", "least_damped", "load_ride_goal",
    "loop_margins", "modes", "multiloop_disk_margin", "rail_psd", "ride_indices", "rms_tracking_error",
    "robustness", "root_locus", "score", "siso_loop", "spectral_abscissa", "stability_map", "steady_curving",
    "track_branches",
]
