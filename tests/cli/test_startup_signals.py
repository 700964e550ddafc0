"""Ctrl-C and SIGTERM during the command's start-up (its heavy imports) end it with one
line and status 130 / 143, never a KeyboardInterrupt traceback."""
import os
import signal
import subprocess
import sys
import time

import pytest


def test_the_entry_point_imports_nothing_heavy_before_its_handler():
    """The handler can only come first if importing the entry point is cheap: no numpy,
    scipy, control or matplotlib in sys.modules after it."""
    code = ("import sys, workbench.app.entry; "
            "print(sorted(m for m in ('numpy', 'scipy', 'control', 'matplotlib', 'cvxpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted (SIGINT)"),
                                             (signal.SIGTERM, 143, "terminated (SIGTERM)")])
def test_a_signal_during_the_heavy_imports_is_one_line(sig, code, word):
    """The console script does ``from workbench.app.entry import main; main()``: the child
    here does the same and says 'ready' just before calling main, whose imports take about
    two seconds; the signal sent 0.2 s after 'ready' lands in them."""
    driver = ("import sys, workbench.app.entry as e; sys.stderr.write('ready\\n'); sys.stderr.flush(); "
              "sys.exit(e.main(['presets']))")
    p = subprocess.Popen([sys.executable, "-c", driver], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True, env=dict(os.environ, PYTHONWARNINGS="ignore"))
    assert p.stderr.readline().strip() == "ready"
    time.sleep(0.2)                        # main() installs its handler at once, then imports for ~2 s
    p.send_signal(sig)
    err = p.stderr.read()
    p.wait(timeout=60)
    assert p.returncode == code, err
    assert err.strip().splitlines() == [f"railwb: {word}"], err
