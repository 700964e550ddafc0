"""Vehicle models of the workbench: parameters with units, equations of motion,
python-control systems (Jeffcoat, *Lateral Dynamics and Control of Rail Vehicles*).

The names below are imported on first use (see :mod:`plants.exports`)."""
from .exports import lazy_exports, register_moved

#: public name → the module that defines it
_EXPORTS = {
    **dict.fromkeys(("CARBODIES", "TRUCKS", "YAW_SECONDARIES", "assemble"), "plants.assembly"),
    "build": "plants.build",
    **dict.fromkeys(("GAIN_NAMES", "GAIN_UNITS"), "plants.control_law"),
    **dict.fromkeys(("ModelError", "ParameterError", "PlausibilityWarning", "SignalError"), "plants.errors"),
    **dict.fromkeys(("params_from_mapping", "params_from_toml"), "plants.loading"),
    **dict.fromkeys(("Output", "SecondOrderModel"), "plants.model"),
    "VehicleParams": "plants.params",
    **dict.fromkeys(("FrequencyResponse", "Plant"), "plants.plant"),
    **dict.fromkeys(("PRESETS", "thesis_baseline", "thesis_example_vehicle", "thesis_riw_baseline"),
                    "plants.presets"),
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

register_moved({"plants.loops": "plants.numerics.stability_margins", "plants.lti": "plants.numerics.lti_response",
                "plants.reduction": "plants.numerics.reduction"})
