"""The thesis replication report: every claim of THESIS_NOTES §3 and the thesis's main
figures, recomputed, beside the thesis's statement, with a verdict."""
from __future__ import annotations

import json

from workbench.app import plotting
from workbench.app.report.claims import compute_claims
from workbench.app.report.markdown import provenance_md as _provenance_md
from workbench.app.report.markdown import table as _table
from workbench.app.report.thesis_figures import FIGURES
from workbench.app.report.writer import staged_directory

DISCREPANCIES = """\
**Claim 17 (example vehicle).** The thesis says the example vehicle's yaw damping
B_b = 1.626e7 slug·in²/s lowers V_c slightly (292 vs 294 ft/s); our model raises it.
The model's characteristic polynomial equals the thesis's Table 3-3 closed form, which
contains B_b through ρ_bb, to 1e-14 (tests/plants/test_models.py), so the equations of
motion as printed are reproduced; the likely cause is a chart or parameter detail of the
original computation. We keep the model.

**Mode labels.** The thesis calls the baseline RPB instability "primary hunting, a
fishtailing motion with large excursions at the rear", and the σ_b = 0 band of Fig. 9-12
yaw-mode primary hunting. Our eigenvectors at those points are truck-dominated and
carbody-lateral-dominated respectively (kinetic-energy split), with front and rear carbody
amplitudes within about 5 % of each other at V_c; the energy-split labels therefore read
differently although the unstable speeds and bands are where the thesis puts them.

**Fig. 7-1.** The thesis reports the low-modulus branch of ε = (x, x, x) going unstable
near x ≈ 10 at 100 mph (oversteer); we find no instability up to x = 200. The loci for
x = 0…5 (the plotted range) have the thesis's shape.

**Fig. 4-8.** With K_b × 0.5 the baseline vehicle is unstable at 100 mph (V_c ≈ 113 ft/s,
ζ ≈ −0.018), so it has no stationary ASD to set beside the thesis's curve; the workbench
used to print a "peak" there (the squared response of an unstable system), which is not a
spectral density. Between K_b × 1 and × 2 the peak falls as the thesis says. The thesis's
K_b × 0.5 curve must come from another speed or parameter set than the one read here.

**Fig. 7-8.** At 100 mph every steering case needs ≤ 0.6 hp; ε = (1,1,1) at 150 mph needs
about 1.06 hp. The chart's speeds are not legible in the OCR text.
"""


def write_replication(study, out_dir, *, force=False, progress=None):
    """Write ``replication.md``, ``numbers.json`` and ``figures/`` into ``out_dir``."""
    with staged_directory(out_dir, force=force) as tmp:
        (tmp / "figures").mkdir()
        claims = compute_claims()
        figs = []
        for fid, fn in FIGURES:
            fig, numbers, thesis, text, verdict = fn()
            name = f"figures/fig-{fid}.png"
            plotting.save(fig, tmp / name)
            figs.append({"id": fid, "thesis": thesis, "workbench": text, "verdict": verdict,
                         "numbers": {k: float(v) for k, v in numbers.items()}, "file": name})
        md = [f"# {study.title}", "",
              "Every claim of THESIS_NOTES §3 and the thesis's main figures, recomputed by the "
              "workbench from its second-order model, beside what the thesis states. Verdicts: "
              "*reproduced*; *reproduced within the chart-reading tolerance* (numbers read from a "
              "chart, or a described trend); *differs* (the reason is given). Regenerate with "
              "`railwb report examples/thesis_replication.toml -o reports/thesis_replication --force`; "
              "`tests/cli/test_replication.py` fails if the numbers drift from `numbers.json`.", ""]
        count = {}
        for c in claims + figs:
            count[c["verdict"]] = count.get(c["verdict"], 0) + 1
        md += ["Summary: " + "; ".join(f"{v} {k}" for k, v in sorted(count.items())) + ".", ""]
        md += ["## Claims (THESIS_NOTES §3)", ""]
        md.append(_table(["#", "claim", "thesis", "workbench", "verdict"],
                         [[c["id"], c["claim"], c["thesis"], c["workbench"], c["verdict"]] for c in claims]))
        md += ["", "## Figures", ""]
        for f in figs:
            md += [f"### Fig. {f['id']}", "", f"- thesis: {f['thesis']}", f"- workbench: {f['workbench']}",
                   f"- verdict: **{f['verdict']}**", "", f"![Fig. {f['id']}]({f['file']})", ""]
        md += ["## Discrepancies", "", DISCREPANCIES]
        md += _provenance_md(study)
        (tmp / "replication.md").write_text("\n".join(md) + "\n")
        (tmp / "numbers.json").write_text(json.dumps({"claims": claims, "figures": figs}, indent=1,
                                                     sort_keys=True, default=float) + "\n")
    return out_dir
