"""Benchmark: the executor seam (issue 19) — 2 dask workers (LocalCluster, processes, one
thread each) against serial on this machine, ratios measured in the same run.

 (a) per-task overhead: 200 no-op tasks on the cluster;
 (b) a 10⁶-point stability map (RC-RPB passive, K_b × speed, 1000 × 1000, full mode): blocks
     of 20 000 points, one task each;
 (c) a study of ≥ 8 designs: the embedded default study read and reported — its 4 syntheses
     (LQG and H2 on the RC-LMO and RC-RPB) one task each, then its 14 scored designs analysed
     and drawn, one task each.
Target: ≥ 1.6× for (b) and (c) on 2 cores.  Serial and parallel runs alternate, three rounds
(the least time of each is reported, all are printed), after one warm-up task per worker so
that the workers' imports are not counted; this process runs BLAS on one thread, as the
workers do.
"""
import os

# one BLAS thread in this process too, as the dask nanny sets for each worker: then serial and
# distributed runs do the same floating-point sums (multithreaded BLAS may differ in a last digit)
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import json  # noqa: E402
import platform  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import plants  # noqa: E402
from workbench.analysis.maps import stability_map  # noqa: E402
from workbench.app.report import write_report  # noqa: E402
from workbench.app.study import DEFAULT_STUDY, parse_study  # noqa: E402
from workbench.parallel import executor  # noqa: E402


#: Rounds of serial / 2-worker runs (the least of each is reported).
REPEATS = 3


def _noop(x):
    return x


def _warm(_):
    """The workers' imports and matplotlib's first figure (not what is measured)."""
    import workbench.analysis.maps  # noqa: F401
    import workbench.app.report.render  # noqa: F401
    from workbench.app import plotting
    fig = plotting.plt.figure()
    fig.savefig(tempfile.mktemp(suffix=".png"))
    plotting.plt.close(fig)
    return 0


def _numbers(path):
    """numbers.json without what is wall-clock or a solver's diagnostic estimate: each
    synthesis's ``solve_time_s`` and SLICOT's ``rcond`` (which differ in the last digit
    between two serial runs as well)."""
    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in ("solve_time_s", "rcond")}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x
    return json.dumps(strip(json.load(open(path))), sort_keys=True)


def main():
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, numpy {np.__version__}")
    p = plants.presets.thesis_baseline()
    fam = {"params": p, "carbody": "rpb"}
    values, speeds = np.linspace(1e6, 8e6, 1000), np.linspace(5.0, 150.0, 1000)
    study = parse_study(DEFAULT_STUDY)
    tmp = tempfile.mkdtemp()

    def read_and_report(out):
        t0 = time.perf_counter()
        write_report(parse_study(DEFAULT_STUDY), out, progress=False)
        return time.perf_counter() - t0

    def timed_map():
        t0 = time.perf_counter()
        m = stability_map(fam, "K_b", values, speeds, mode="full", progress=False)
        return time.perf_counter() - t0, m

    write_report(study, f"{tmp}/warm", progress=False)             # this process's first-use costs
    os.environ["RAILWB_WORKERS"] = "2"
    ts_map, td_map, ts_rep, td_rep = [], [], [], []
    # serial and 2 workers alternately, REPEATS times (this machine's 2 cores are shared: the
    # least time of each is the one least disturbed); a fresh LocalCluster each round
    for r in range(REPEATS):
        t, serial_map = timed_map()
        ts_map.append(t)
        ts_rep.append(read_and_report(f"{tmp}/serial{r}"))
        with executor("local") as ex:
            client = ex.client
            client.gather(client.map(_warm, range(4), pure=False))
            if r == 0:
                t0 = time.perf_counter()
                client.gather(client.map(_noop, range(200), pure=False))
                per_task = (time.perf_counter() - t0) / 200
                print(f"(a) per-task overhead: {1e3 * per_task:.2f} ms (200 no-op tasks)")
            t, dist_map = timed_map()
            td_map.append(t)
            write_report(study, f"{tmp}/warm2-{r}", progress=False)     # the workers' first-use costs
            td_rep.append(read_and_report(f"{tmp}/dask{r}"))
    same_map = np.array_equal(serial_map.abscissa, dist_map.abscissa)
    print(f"(b) 10^6-point stability map: serial {min(ts_map):.2f} s, 2 workers {min(td_map):.2f} s, "
          f"speed-up {min(ts_map) / min(td_map):.2f}× (target ≥ 1.6; least of {REPEATS} runs each; all runs "
          f"{', '.join(f'{a:.1f}/{b:.1f}' for a, b in zip(ts_map, td_map))} s); identical: {'yes' if same_map else 'NO'}")
    md = all(open(f"{tmp}/serial{r}/report.md", "rb").read() == open(f"{tmp}/dask{r}/report.md", "rb").read()
             for r in range(REPEATS))
    nums = all(_numbers(f"{tmp}/serial{r}/numbers.json") == _numbers(f"{tmp}/dask{r}/numbers.json")
               for r in range(REPEATS))
    print(f"(c) the default study read and reported ({len(study.designs)} designs, 4 syntheses): serial "
          f"{min(ts_rep):.1f} s, 2 workers {min(td_rep):.1f} s, speed-up {min(ts_rep) / min(td_rep):.2f}× (target "
          f"≥ 1.6; least of {REPEATS}; all runs {', '.join(f'{a:.1f}/{b:.1f}' for a, b in zip(ts_rep, td_rep))} s); "
          f"report.md byte-identical: {'yes' if md else 'NO'}; numbers.json identical but for solve times and "
          f"SLICOT's rcond: {'yes' if nums else 'NO'}")


if __name__ == "__main__":
    main()
