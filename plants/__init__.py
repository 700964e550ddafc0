"""Vehicle models of the workbench: parameters with units, equations of motion,
python-control systems (Jeffcoat, *Lateral Dynamics and Control of Rail Vehicles*)."""
from .assembly import CARBODIES, TRUCKS, YAW_SECONDARIES, assemble
from .build import build
from .control_law import GAIN_NAMES, GAIN_UNITS
from .errors import ModelError, ParameterError, PlausibilityWarning, SignalError
from .loading import params_from_mapping, params_from_toml
from .model import Output, SecondOrderModel
from .params import VehicleParams
from .plant import FrequencyResponse, Plant
from .presets import PRESETS, thesis_baseline, thesis_example_vehicle, thesis_riw_baseline
from .moved import register_moved

register_moved({"plants.loops": "plants.numerics.stability_margins", "plants.lti": "plants.numerics.lti_response",
                "plants.reduction": "plants.numerics.reduction"})

__all__ = [
    "CARBODIES", "TRUCKS", "YAW_SECONDARIES", "GAIN_NAMES", "GAIN_UNITS",
    "ModelError", "ParameterError", "PlausibilityWarning", "SignalError",
    "Output", "SecondOrderModel", "VehicleParams", "FrequencyResponse", "Plant", "PRESETS",
    "assemble", "build", "params_from_mapping", "params_from_toml",
    "thesis_baseline", "thesis_example_vehicle", "thesis_riw_baseline",
]
