"""Public names are imported on first use, and the module paths of the flat layout before
the closed-loop core still import — the very same module objects — with a
DeprecationWarning naming the new path (for one release)."""
import importlib
import subprocess
import sys
import warnings

import pytest

OLD_NEW = [("workbench.scoring", "workbench.analysis.scorecard"), ("workbench.margins", "workbench.analysis.margins"),
           ("workbench.certified_bound", "workbench.certificates.certified_bound"),
           ("workbench.scheduling", "workbench.certificates.synthesis"),
           ("workbench.report.render", "workbench.app.report.render"), ("plants.loops", "plants.numerics.stability_margins"),
           ("controllers.design.lpv", "controllers.design.lpv_synthesis"),
           ("controllers.design.schedule", "controllers.scheduled")]


@pytest.mark.parametrize("old, new", OLD_NEW)
def test_old_module_paths_are_the_new_modules_with_a_warning(old, new):
    sys.modules.pop(old, None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mod = importlib.import_module(old)
    assert mod is importlib.import_module(new)
    assert any(w.category is DeprecationWarning and f"{old} has moved to {new}" in str(w.message) for w in caught)


def test_public_names_resolve_lazily_to_their_definitions():
    """``import workbench`` loads no analysis; each public name is the function its module
    defines (so ``workbench.certify`` is the function, not a module of that name)."""
    code = ("import sys, workbench; print('workbench.analysis.scorecard' in sys.modules); "
            "import workbench.analysis.scorecard as s, workbench.certificates.certify as c; "
            "print(workbench.score is s.score, workbench.certify is c.certify, callable(workbench.compare))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "True", "True", "True"]
    import workbench
    assert set(workbench.__all__) <= set(dir(workbench))
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        workbench.no_such_name
