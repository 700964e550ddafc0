"""Controllers acting on the vehicle models (thesis Ch. 6–8 and modern designs)."""
from .asymmetric import passive_asymmetric
from .convert import as_controller, gains_controller
from .gains import GeneralGains
from .io import load_controller, save_controller
from .protocol import Controller, FixedController, controller
from .scheduled import SCHEDULE_RULE, ScheduledController
from .steering import relative_steering, steering_scale
from .systems import close_loop, relative_steering_controller

from plants.exports import register_moved

register_moved({"controllers.design.lpv": "controllers.design.lpv_synthesis",
                "controllers.design.schedule": "controllers.scheduled",
                "controllers.design.options": "plants.validation"})

__all__ = ["Controller", "FixedController", "GeneralGains", "SCHEDULE_RULE", "ScheduledController", "as_controller",
           "close_loop", "controller", "gains_controller", "load_controller", "passive_asymmetric",
           "relative_steering", "relative_steering_controller", "save_controller", "steering_scale"]
