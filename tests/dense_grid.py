"""The independent check of every certificate test: closed-loop eigenvalues assembled afresh
at speeds uniform in V (so not a certificate's own θ grid)."""
import numpy as np

from controllers import ScheduledController
from plants.realization import system_matrix
from workbench import as_model
from workbench.analysis.scorecard import damping_ratios

FT = 0.3048
N_DENSE = 2000


def dense(family, speed_range, controller=None, n=N_DENSE):
    """(max Re λ (1/s), min ζ) over n speeds, assembled without the certificate's code."""
    lo, hi = speed_range
    V = np.linspace(lo, hi, n)
    if controller is None or not isinstance(controller, ScheduledController):
        fam = dict(family) if controller is None else dict(family, controller=controller)
        lam = np.linalg.eigvals(system_matrix(as_model(fam), V))
    else:
        lam = np.stack([np.linalg.eigvals(system_matrix(as_model(dict(family, controller=controller(v))), v))
                        for v in V])
    return lam.real.max(), damping_ratios(lam).min()
