"""Reports: byte-identical Markdown, valid PNGs, safe writing, --force, default study."""
import re
from pathlib import Path

import pytest

from workbench.cli import main
from workbench.report import ReportExistsError, write_report
from workbench.report import render
from workbench.study import load_study

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def small_study():
    return load_study(EXAMPLES / "steering_gains_study.toml")


def _links(md):
    return re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)


def test_report_is_deterministic_and_complete(tmp_path, small_study):
    a = write_report(small_study, tmp_path / "a")
    b = write_report(small_study, tmp_path / "b")
    ma, mb = (a / "report.md").read_bytes(), (b / "report.md").read_bytes()
    assert ma == mb
    md = ma.decode()
    links = _links(md)
    assert links
    for rel in links:
        data = (a / rel).read_bytes()
        assert data.startswith(PNG) and len(data) > 1000
    assert small_study.digest in md and "Provenance" in md and "Comparison of designs" in md
    assert "**" in md                                            # best values marked
    for section in ("Critical speeds", "Ride quality", "Loop margins", "Tracking, curving"):
        assert section in md


def test_existing_report_needs_force(tmp_path, small_study, capsys):
    out = tmp_path / "r"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    with pytest.raises(ReportExistsError):
        write_report(small_study, out)
    assert (out / "keep.txt").exists()
    code = main(["report", str(EXAMPLES / "steering_gains_study.toml"), "-o", str(out)])
    assert code == 2 and "--force" in capsys.readouterr().err
    code = main(["report", str(EXAMPLES / "steering_gains_study.toml"), "-o", str(out), "--force"])
    assert code == 0 and (out / "report.md").exists() and not (out / "keep.txt").exists()


def test_interrupted_write_leaves_nothing(tmp_path, small_study, monkeypatch):
    calls = {"n": 0}
    real = render._figures

    def boom(*a, **k):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(render, "_figures", boom)
    with pytest.raises(KeyboardInterrupt):
        write_report(small_study, tmp_path / "r")
    assert list(tmp_path.iterdir()) == []                     # no report, no temp dir


def test_default_study_report(tmp_path, capsys):
    """The README's main job: railwb report on the embedded default study."""
    code = main(["report", "-o", str(tmp_path / "report")])
    assert code == 0
    md = (tmp_path / "report" / "report.md").read_text()
    for name in ("RC-LMO, passive", "RC-RPB, steering ε=(1, 1, 1)", "RIW-RPB, passive",
                 "RC-LMO, asymmetric κ=(0.25, 0.5)"):
        assert f"## {name}" in md
    assert md.count("### 100 mph") == 1 and "### 200 mph" in md
    for rel in _links(md):
        assert (tmp_path / "report" / rel).read_bytes().startswith(PNG)
