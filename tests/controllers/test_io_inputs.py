"""Saved controllers and scorecards at the design layer's edges (issue 16, points 11-12):
package-level load/save, a repeated signal name refused when saving (it was refused only
on load), a directory given as the file, LMO and RPB scorecards never ranked together."""
import control as ct
import pytest

import plants
from plants import ModelError


def _k(inputs=("dy_rel",)):
    return ct.ss([], [], [], [[1.0] * len(inputs)], inputs=list(inputs), outputs=["T_bc"], name="k")


def test_load_and_save_at_package_level(tmp_path):
    import controllers
    from controllers import io
    assert controllers.load_controller is io.load_controller and controllers.save_controller is io.save_controller
    assert {"load_controller", "save_controller"} <= set(controllers.__all__)
    K = controllers.load_controller(controllers.save_controller(tmp_path / "k.mat", _k(), carbody="lmo"))
    assert list(K.input_labels) == ["dy_rel"]


def test_save_refuses_repeated_names(tmp_path):
    from controllers.io import save_controller
    with pytest.raises(ModelError, match=r"k.mat: the controller's inputs repeat a name \(2 inputs, distinct names \['dy_rel'\]\)"):
        save_controller(tmp_path / "k.mat", _k(("dy_rel", "dy_rel")))
    assert not (tmp_path / "k.mat").exists()


@pytest.mark.parametrize("name", ["", "d.mat"])
def test_design_save_to_a_directory_names_it(tmp_path, name):
    from controllers.design import Design
    target = tmp_path / name
    target.mkdir(exist_ok=True)
    with pytest.raises(ModelError, match=r"is a directory; give a file name in it"):
        Design(_k(), "given").save(target)


def test_compare_refuses_mixed_carbodies():
    from workbench import score
    from workbench import compare
    p = plants.thesis_baseline()
    a = score(dict(params=p, carbody="lmo"), speeds=["100 mph"], speed_range=(1, 50), margins=False, name="lmo")
    b = score(dict(params=p, carbody="rpb"), speeds=["100 mph"], speed_range=(1, 50), margins=False, name="rpb")
    with pytest.raises(ValueError, match=r"compare: 'lmo' is an LMO carbody and 'rpb' an RPB; compare the scorecards "
                                         r"of one carbody at a time"):
        compare([a, b])
    assert compare([a]).sentence(0).startswith("At 100 mph")
