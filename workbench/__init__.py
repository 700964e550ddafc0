"""Analyses of the workbench: what we ask of a vehicle model."""
from .family import as_model
from .modes import Mode, modes
from .stability import CriticalSpeeds, critical_speeds, least_damped, spectral_abscissa

__all__ = ["as_model", "Mode", "modes", "CriticalSpeeds", "critical_speeds", "least_damped",
           "spectral_abscissa"]
