"""Controllers acting on the vehicle models (thesis Ch. 6–8 and modern designs)."""
from .asymmetric import passive_asymmetric
from .gains import GeneralGains
from .steering import relative_steering, steering_scale

__all__ = ["GeneralGains", "passive_asymmetric", "relative_steering", "steering_scale"]
from .systems import close_loop, relative_steering_controller  # noqa: E402

__all__ += ["close_loop", "relative_steering_controller"]
