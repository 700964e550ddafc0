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


def main(argv=None) -> int:
    """Install the start-up handlers, import the command line, run it."""
    old = install_startup_handlers()
    from workbench.app.cli import main as run          # the heavy imports
    for s, h in old.items():
        signal.signal(s, h)
    return run(argv)
