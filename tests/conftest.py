"""Shared fixtures: the canonical vehicles of the thesis, and unit constants."""
import os
import sys
from pathlib import Path

# One BLAS thread per test process (and the railwb processes the tests start, which inherit
# the environment), unless the caller chose otherwise: the matrices here are 16-400 states,
# where OpenBLAS's threads cost more than they give, and on a loaded 2-core machine they
# multiply the suite's CPU time (an RPB LQR at 50 mph: 3.3 s CPU threaded, 0.6 s on one).
# Set before numpy is first imported (pytest itself imports none of it).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))  # for tests/thesis_tables.py

import plants  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: Example studies whose loading synthesises whole-range designs (minutes): loaded only by
#: the slow test tests/cli/test_cli.py::test_slow_example_studies_parse; their committed
#: report is checked by tests/cli/test_designs_report.py.
SLOW_EXAMPLES = ("design_study.toml",)

MPH = 0.44704
FT = 0.3048
INCH = 0.0254


@pytest.fixture(scope="session")
def baseline():
    return plants.thesis_baseline()


@pytest.fixture(scope="session")
def riw_baseline():
    return plants.thesis_riw_baseline()


@pytest.fixture(scope="session")
def example_vehicle():
    return plants.thesis_example_vehicle()


@pytest.fixture(scope="session")
def example_studies():
    """{file name: Study} of every example study but SLOW_EXAMPLES, each read from its file
    once per session: reading a study designs its controllers (the default study's LQG and
    H2 laws on two carbodies, with their order reductions), which several tests need."""
    from workbench.app.study import load_study
    return {p.name: load_study(p) for p in sorted(EXAMPLES.glob("*.toml")) if p.name not in SLOW_EXAMPLES}


@pytest.fixture(scope="session")
def fixed_lmo(baseline):
    """The whole-range fixed structured law on the RC-LMO baseline with every option at its
    default (fixed_structured(baseline, "lmo")), designed once: tests/controllers/
    test_whole_range.py checks it, tests/cli/test_design_cli.py's study designs the same."""
    from controllers.design import fixed_structured
    return fixed_structured(baseline, "lmo")
