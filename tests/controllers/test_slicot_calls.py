"""SLICOT runs in a child process with a time limit: its time-out advice names only the
options the caller has, and its failures arrive as one non-empty line."""
import importlib

import numpy as np
import pytest

from controllers.design import DesignProblem, SynthesisError, h2, hinf

hinf_module = importlib.import_module("controllers.design.hinf")


@pytest.fixture(scope="module")
def lmo100(baseline):
    return DesignProblem(baseline, "lmo", speed="100 mph")


def test_time_out_advice_names_only_the_callers_options(lmo100):
    with pytest.raises(SynthesisError) as e:
        h2(lmo100, time_limit_s=1e-6)
    assert "raise time_limit_s" in str(e.value) and "bisection" not in str(e.value)
    with pytest.raises(SynthesisError, match=r"raise time_limit_s or use method='bisection'"):
        hinf(lmo100, time_limit_s=1e-6)


def test_a_slicot_failure_is_one_line_that_says_something():
    """SB10HD on a plant with no stabilising controller (A unstable, B2 = 0) fails inside
    SLICOT; its message (which starts with a newline) reaches the caller as one line."""
    n = 2
    A = np.array([[1.0, 0.0], [0.0, 2.0]])
    B = np.hstack([np.eye(n), np.zeros((n, 1))])
    C = np.vstack([np.eye(n), np.ones((1, n))])
    D = np.zeros((3, 3))
    D[:2, 2] = 0.0
    D[2, :2] = 1.0
    with pytest.raises(SynthesisError) as e:
        hinf_module.run_slicot("sb10hd", n, 3, 3, 1, 1, A, B, C, D, time_limit_s=30)
    msg = str(e.value)
    assert "\n" not in msg and msg.split("failed: ", 1)[1].split(": ", 1)[1].strip()
