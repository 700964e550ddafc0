"""One design of a report as a unit of work (:mod:`workbench.parallel`): sent as plain data,
rebuilt in the worker, analysed and drawn there, returned as its numbers, its Markdown and
its figures' PNG bytes — the same function serially and on dask workers, so the report does
not depend on where its designs ran.

python-control's StateSpace does not pickle (python-control #1162: a lambda in its
``__init__``), so a controller travels as its matrices, signal names and meta; a designed
controller's synthesis travels as the facts the report prints (method, info, speed).
"""
from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

from controllers.plain import system_from_plain, system_to_plain

__all__ = ["plain_design", "design_of", "design_task", "run_task", "SynthesisFacts"]


@dataclasses.dataclass(frozen=True)
class SynthesisFacts:
    """What the report reads of a :class:`controllers.design.Design` (plain data).

    Attributes
    ----------
    method : str
    info : dict
    speed_m_s : float or None
        The design speed, m/s.
    fact_lines : tuple of str
        :meth:`controllers.design.Design.facts`.
    """

    method: str
    info: dict
    speed_m_s: float | None
    fact_lines: tuple

    def facts(self) -> list:
        """The design's re-checked facts (as the Design gives them).

        Returns
        -------
        list of str
        """
        return list(self.fact_lines)


def _plain_controller(obj):
    """The controller as it travels: a scheduled law as itself (it pickles by its plain
    data), a fixed one as its StateSpace's plain data with its ``meta``."""
    from controllers.protocol import controller
    K = controller(obj)
    if K.scheduled:
        return K
    return {"system": system_to_plain(K.system), "meta": dict(K.meta)}


def _controller(d):
    """The controller back: a scheduled law as such, a fixed one as its StateSpace with its
    ``meta`` attached (as :func:`controllers.load_controller` gives it), which every analysis
    takes."""
    if not isinstance(d, dict):
        return d
    K = system_from_plain(d["system"])
    K.meta = dict(d["meta"])
    return K


def plain_design(design) -> dict:
    """A :class:`workbench.app.study_records.StudyDesign` as plain data (see the module
    docstring).

    Parameters
    ----------
    design : StudyDesign

    Returns
    -------
    dict
    """
    fam = dict(design.family)
    if fam.get("controller") is not None:
        fam["controller"] = _plain_controller(fam["controller"])
    synth = design.synthesis
    facts = None if synth is None else SynthesisFacts(synth.method, synth.info, synth.speed_m_s, tuple(synth.facts()))
    return {"fields": dataclasses.replace(design, family={}, synthesis=None), "family": fam, "synthesis": facts}


def design_of(plain):
    """The :class:`workbench.app.study_records.StudyDesign` of :func:`plain_design`'s data."""
    fam = dict(plain["family"])
    if fam.get("controller") is not None:
        fam["controller"] = _controller(fam["controller"])
    return dataclasses.replace(plain["fields"], family=fam, synthesis=plain["synthesis"])


def run_task(task):
    """One time-domain run of one design (a unit of work of the report's ``time``
    section): ``(plain design, study without designs, kind, speed m/s)`` → its metrics (or
    why there is no bounded run) and its history cut to what the figures draw
    (:func:`workbench.app.study_time.one_run`).

    Parameters
    ----------
    task : tuple

    Returns
    -------
    tuple
    """
    from workbench.app.study_time import one_run
    plain, study, kind, speed = task
    return one_run(design_of(plain), study, kind, speed, keep=True)


def design_task(task) -> dict:
    """Analyse and draw one design: ``(plain design, study without designs, saved files,
    its time-domain runs or None)`` → ``{"res": numbers, "md": lines, "pngs": {file name:
    PNG bytes}}``.

    Parameters
    ----------
    task : tuple

    Returns
    -------
    dict
    """
    from workbench.app.report.markdown import slug
    from workbench.app.report.render import _design_md, _figures, analyze
    from workbench.app.report.time_section import design_time_md, time_results
    plain, study, files, runs = task
    design = design_of(plain)
    with tempfile.TemporaryDirectory() as tmp:
        figdir = Path(tmp)
        res, objs = analyze(design, study)
        if design.name in files:
            res["saved"] = files[design.name]
        figs = _figures(design, res, objs, study, figdir, slug(design.name))
        if "time" in study.sections:
            res["time"], tfigs = time_results(design, study, figdir, slug(design.name), runs)
            figs.update(tfigs)
        md = _design_md(res, figs, study, files)
        if "time" in study.sections:
            md += design_time_md(figs)
        pngs = {p.name: p.read_bytes() for p in sorted(figdir.iterdir())}
    return {"res": res, "md": md, "pngs": pngs}
