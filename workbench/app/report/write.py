"""Writing a report: its designs as units of work (:mod:`workbench.parallel`, one
:func:`workbench.app.report.design_task.design_task` each), then the sections across them
(comparison, bounds, certificates, targets, time domain) and the provenance."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from workbench.app.report.certificate_section import certificates, certificates_md
from workbench.app.report.comparison import bounds_md, comparison_md
from workbench.app.report.design_task import design_task, plain_design, run_task
from workbench.app.report.markdown import provenance_md
from workbench.app.report.saved import controller_files
from workbench.app.report.targets import targets_md
from workbench.app.report.time_section import time_md, track_figure
from workbench.app.report.writer import staged_directory
from workbench.parallel import pmap

__all__ = ["write_report"]


def _cost(design, study) -> float:
    """A rough relative cost of a design's analysis, for the order of the units of work only
    (measured on the default study: the RPB twice the LMO, a thesis law's stability map half
    again, a controller's loops and margins growing with its states)."""
    sec = set(study.sections)
    c = 2.0 if design.family.get("carbody") == "rpb" else 1.0
    if "map" in sec and design.synthesis is None:
        c *= 1.5
    K = getattr(design.synthesis, "controller", None)
    c *= 1.0 + (getattr(K, "nstates", 0) or 0) / 20.0
    if "time" in sec:
        c += 1.0
    return c


def _time_runs(plains, scored, lite, progress) -> list:
    """The time section's runs, one unit of work per design × track × speed (the costliest
    designs first), gathered per design as :func:`workbench.app.study_time.design_runs`."""
    from workbench.app.study_time import collect, run_jobs
    jobs = run_jobs(lite)
    tasks = [(i, job) for i in sorted(range(len(scored)), key=lambda i: -_cost(scored[i], lite)) for job in jobs]
    # a run needs the design's family and controller, not its synthesis's facts (an LPV law's
    # carry its Lyapunov matrices): those stay here
    bare = [dict(p, synthesis=None) for p in plains]
    done = pmap(run_task, [(bare[i], lite, k, v) for i, (k, v) in tasks], label="time-domain runs",
                progress=progress)
    outs = {i: [] for i in range(len(scored))}
    for (i, _), out in zip(tasks, done):
        outs[i].append(out)
    return [collect(jobs, outs[i], keep=True) for i in range(len(scored))]


def write_report(study, out_dir, *, force=False, progress=None, timestamp=None) -> Path:
    """Compute every design of ``study`` and write ``report.md``, ``numbers.json`` and
    ``figures/*.png`` (and, with the 'designs' section, ``controllers/*.mat``) into
    ``out_dir`` (safely, see :mod:`workbench.app.report.writer`).  The Markdown is
    byte-identical for the same study unless ``timestamp`` is given.  A study whose
    sections include 'replication' writes the thesis replication report."""
    if "replication" in study.sections:
        from workbench.app.report.replication import write_replication
        return write_replication(study, out_dir, force=force, progress=progress)
    with staged_directory(out_dir, force=force) as tmp:
        figdir = tmp / "figures"
        figdir.mkdir()
        files = controller_files(study, tmp) if "designs" in study.sections else {}
        results, md_designs = [], []
        scored = [d for d in study.designs if not d.bound]
        bounds = [d for d in study.designs if d.bound]
        # one unit of work per design (workbench.parallel: serial, or one task per design on
        # dask workers): plain data in, numbers, Markdown and PNG bytes out
        lite = dataclasses.replace(study, designs=[])
        plains = [plain_design(d) for d in scored]
        runs = _time_runs(plains, scored, lite, progress) if "time" in study.sections else [None] * len(scored)
        tasks = [(p, lite, files, r) for p, r in zip(plains, runs)]
        # the costliest first (a stability map per thesis law; the RPB twice the LMO), so two
        # workers finish together; the results are put back in the study's order
        order = sorted(range(len(tasks)), key=lambda i: -_cost(scored[i], study))
        done = pmap(design_task, [tasks[i] for i in order], label=f"report {study.name}", progress=progress)
        outs = [None] * len(tasks)
        for i, out in zip(order, done):
            outs[i] = out
        for out in outs:
            for fname, data in out["pngs"].items():
                (figdir / fname).write_bytes(data)
            results.append(out["res"])
            md_designs += out["md"]
        md = [f"# {study.title}", ""]
        if timestamp:
            md += [f"Generated {timestamp}.", ""]
        md += [f"{len(study.designs)} designs at {len(study.speeds)} speeds. Units: SI unless stated; "
               "mph, ft/s, inches and hp are given beside them where the thesis uses them.", ""]
        if "comparison" in study.sections:
            md += comparison_md(results, study)
        if bounds:
            md += bounds_md(bounds, study)
        items = None
        if "certificates" in study.sections:
            items = certificates(study)
            md += certificates_md(items, study)
            cert_json = {n: {"certificate": c.to_dict(), "largest_certified": None if b is None else b.to_dict(),
                             "robustness": None if r is None else r.to_dict(), "synthesis_certificate": own}
                         for n, c, b, r, own in items}
            (tmp / "certificates.json").write_text(json.dumps(cert_json, indent=1, sort_keys=True, default=float) + "\n")
        md += targets_md(results, study, items)
        if "time" in study.sections:
            md += time_md(results, study, track_figure(study, figdir))
        md += md_designs
        md += provenance_md(study)
        (tmp / "report.md").write_text("\n".join(md) + "\n")
        (tmp / "numbers.json").write_text(json.dumps(results, indent=1, sort_keys=True, default=float) + "\n")
    return Path(out_dir)
