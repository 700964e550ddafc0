"""Every code block of the docs and of the README, and every script in examples/, runs —
so a renamed function breaks a test, not a reader.

The pages' ``python`` and ``console`` blocks run in order (one namespace per page, in a
temporary directory whose ``reports/`` and ``examples/`` are the repository's), and what
each prints must be the ``output`` shown under it: the text exactly, each number to 2 %
(see ``docs/_tools/snippets.py``, which also rewrites the outputs with ``--update``).
Blocks after a ``<!-- test: slow -->`` mark run with ``-m slow`` only.
"""
from __future__ import annotations

import contextlib
import io
import runpy
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "docs" / "_tools"))
import snippets  # noqa: E402

PAGES = sorted(p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts) + [ROOT / "README.md"]
RUNNABLE = [p for p in PAGES if snippets.blocks(p)]
SLOW_PAGES = [p for p in RUNNABLE if any(b.slow for b in snippets.blocks(p))]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def _id(p: Path) -> str:
    return str(p.relative_to(ROOT))


def _check(page, include_slow):
    problems = snippets.run_page(page, include_slow=include_slow)
    assert not problems, "\n\n".join(
        f"{where}: {what}\n--- the page shows\n{exp}\n--- the code printed\n{got}" for where, what, exp, got in problems)


def test_pages_found():
    """The guide, the physics pages and the references have runnable blocks; the
    time-domain page is the placeholder its author fills."""
    names = {_id(p) for p in RUNNABLE}
    for page in ("docs/guide/vehicle.md", "docs/guide/design.md", "docs/guide/whole-range.md",
                 "docs/guide/reports.md", "docs/physics/signs.md", "docs/reference/python-api.md", "README.md"):
        assert page in names


@pytest.mark.parametrize("page", RUNNABLE, ids=_id)
def test_page_blocks(page):
    """The page's blocks up to its first slow mark print what the page shows."""
    _check(page, include_slow=False)


@pytest.mark.slow
@pytest.mark.parametrize("page", SLOW_PAGES, ids=_id)
def test_page_blocks_all(page):
    """Every block of the page, the slow ones too (whole-range designs, the CLI runs)."""
    _check(page, include_slow=True)


@pytest.mark.parametrize("script", EXAMPLES, ids=_id)
def test_example_runs(script, tmp_path, monkeypatch):
    """Each example script runs to the end (in this process: the imports are shared),
    in a temporary directory, with that directory as its output argument."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", [str(script), str(tmp_path / ("out.npz" if script.stem == "quickstart" else ""))])
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        runpy.run_path(str(script), run_name="__main__")
    assert buf.getvalue().strip(), f"{script.name} printed nothing"
    assert not list(ROOT.glob("*.npz")) and not list(ROOT.glob("*.mat")), "an example wrote into the repository"


def test_snippet_output_comparison():
    """The comparison is the text exactly and the numbers to 2 %: a changed word or a
    number moved by more fails; rounding in the last digit and solve times pass."""
    same = snippets.same_output
    assert same("ζ = 0.0435 at 0.927 Hz", "ζ = 0.0436 at 0.927 Hz")
    assert not same("ζ = 0.0435 at 0.927 Hz", "ζ = 0.0535 at 0.927 Hz")
    assert not same("loses stability", "regains stability")
    assert same("CLARABEL optimal in 0.152 s; margin 8.55e-07", "CLARABEL optimal in 1.9 s; margin 8.56e-07")
    assert not same("19 states", "20 states")
    assert not same("a\nb", "a")
