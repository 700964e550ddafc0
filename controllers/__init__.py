"""Controllers acting on the vehicle models (thesis Ch. 6–8 and modern designs)."""
from .asymmetric import passive_asymmetric
from .convert import as_controller, gains_controller
from .gains import GeneralGains
from .io import load_controller, save_controller
from .steering import relative_steering, steering_scale
from .systems import close_loop, relative_steering_controller

__all__ = ["GeneralGains", "as_controller", "close_loop", "gains_controller", "load_controller",
           "passive_asymmetric",
           "relative_steering", "relative_steering_controller", "save_controller", "steering_scale"]
