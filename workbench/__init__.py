"""Analyses of the workbench: what we ask of a vehicle model.

Every analysis returns a result object (arrays, numbers, units in the field
names) with ``.to_dict()``; none draws — see :mod:`workbench.plotting`.
"""
from .curving import SteadyCurving, closed_form_lmo, steady_curving
from .family import as_model
from .maps import StabilityMap, stability_map
from .margins import LoopMargins, broken_loop, loop_margins
from .modes import Mode, modes
from .power import ControlPower, control_power
from .ride import AccelerationPSD, RideIndices, acceleration_psd, rail_psd, ride_indices
from .ride_goals import RideGoal, load_ride_goal
from .rootlocus import RootLocus, root_locus, siso_loop, track_branches
from .stability import CriticalSpeeds, critical_speeds, least_damped, spectral_abscissa
from .summary import DesignSummary, design_summary
from .tracking import TrackingError, rms_tracking_error

__all__ = [
    "AccelerationPSD", "ControlPower", "CriticalSpeeds", "DesignSummary", "LoopMargins", "Mode", "RideGoal", "RideIndices",
    "RootLocus", "StabilityMap", "SteadyCurving", "TrackingError",
    "acceleration_psd", "as_model", "broken_loop", "design_summary", "loop_margins", "closed_form_lmo", "control_power", "critical_speeds",
    "least_damped", "load_ride_goal", "modes", "rail_psd", "ride_indices", "rms_tracking_error",
    "root_locus", "siso_loop", "spectral_abscissa", "stability_map", "steady_curving",
    "track_branches",
]
