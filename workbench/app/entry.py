"""The ``railwb`` command's entry point: Ctrl-C and SIGTERM are handled from the first
instant, before the heavy imports (numpy, scipy, python-control, cvxpy, matplotlib) that
take a second or two — a signal then ends the command with one line and status 130 / 143,
as it does later in :func:`workbench.app.cli.main` (which installs its own handler)."""
from __future__ import annotations

import os
import signal
import sys

EXIT_SIGINT, EXIT_SIGTERM = 130, 143


def _quit(signum, frame):
    term = signum == signal.SIGTERM
    sys.stderr.write(f"railwb: {'terminated (SIGTERM)' if term else 'interrupted (SIGINT)'}\n")
    sys.stderr.flush()
    os._exit(EXIT_SIGTERM if term else EXIT_SIGINT)


def install_startup_handlers() -> dict:
    """Handle SIGINT/SIGTERM by one line and exit status; returns the previous handlers."""
    return {s: signal.signal(s, _quit) for s in (signal.SIGINT, signal.SIGTERM)}


#: BLAS on one thread for the command (unless the environment says otherwise), set before
#: numpy is imported: the workbench's matrices are small (at most a few hundred states), so a
#: second BLAS thread does not pay (measured: the default study's report 29.1 s on one
#: thread, 33.2 s on two, 2 cores), and a dask worker runs one thread too — so a report
#: is byte-identical whether its designs ran here or on workers (multithreaded sums may
#: differ in a last digit).
BLAS_THREADS = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def main(argv=None) -> int:
    """Install the start-up handlers, set BLAS to one thread (:data:`BLAS_THREADS`, where the
    environment does not choose), import the command line, run it."""
    old = install_startup_handlers()
    for k, v in BLAS_THREADS.items():
        os.environ.setdefault(k, v)
    from workbench.app.cli import main as run          # the heavy imports
    for s, h in old.items():
        signal.signal(s, h)
    return run(argv)
