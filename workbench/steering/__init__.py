"""Controllers that steer: the pure-rolling curving target (Eq. 10.2.21) and a steering
path added to a whole-range feedback law (:mod:`.law`), as a study design (:mod:`.design`)."""
from workbench.steering.design import steering_design
from workbench.steering.law import steering_law
from workbench.steering.quasi_static import QuasiStatic, pure_rolling_yR, quasi_static

__all__ = ["QuasiStatic", "pure_rolling_yR", "quasi_static", "steering_design", "steering_law"]
