"""The executor seam (workbench.parallel): the same answers serially and on a LocalCluster of
2 worker processes — a stability map, a Monte Carlo, a report — bit for bit; a worker killed
mid-run; an unreachable scheduler; BLAS at one thread per worker; the serial path never
imports dask."""
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import plants
from workbench.parallel import Executor, executor, pmap, scheduler_from, worker_threads

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    """One LocalCluster of 2 worker processes (one thread each) for the module."""
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       silence_logs=50)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def _square_after(task):
    x, wait = task
    time.sleep(wait)
    return x * x


def test_serial_path_never_imports_dask():
    """A map and a stability map run serially in a fresh interpreter leave dask.distributed
    unimported (its import costs seconds and it is an optional extra).  (pint imports dask's
    core on its own when dask is installed — its dask facet — which workbench does not use.)"""
    code = ("import sys, numpy as np, plants\n"
            "from workbench.parallel import pmap\n"
            "from workbench.analysis.maps import stability_map\n"
            "assert pmap(abs, [-1, 2]) == [1, 2]\n"
            "p = plants.presets.thesis_baseline()\n"
            "stability_map({'params': p}, 'K_b', np.linspace(1e6, 4e6, 3), np.linspace(10, 90, 4))\n"
            "assert not any(m.startswith('distributed') for m in sys.modules), "
            "sorted(m for m in sys.modules if 'distributed' in m)\n")
    env = dict(os.environ)
    env.pop("RAILWB_SCHEDULER", None)
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=120)


def test_scheduler_names_are_checked(monkeypatch):
    assert scheduler_from(None) is None and scheduler_from("serial") is None
    assert scheduler_from("local") == "local" and scheduler_from("tcp://h:1") == "tcp://h:1"
    monkeypatch.setenv("RAILWB_SCHEDULER", "local")
    assert scheduler_from(None) == "local"
    with pytest.raises(ValueError, match="expected 'serial', 'local' or an address"):
        scheduler_from("cluster9")
    for bad in ("tcp://", "tcp://h", "tcp://h:0", "tcp://h:65536", "inproc://x", "tcp://h:1:2"):
        with pytest.raises(ValueError, match=r"^scheduler = .*port 1…65535"):
            scheduler_from(bad)
    assert scheduler_from("tls://[::1]:8786") == "tls://[::1]:8786"
    monkeypatch.setenv("RAILWB_SCHEDULER", "cluster9")               # from the environment: says so
    with pytest.raises(ValueError, match=r"^RAILWB_SCHEDULER = 'cluster9'"):
        scheduler_from(None)


def test_map_on_workers_is_the_serial_map_in_order(client):
    """Results come back in the order of the items whatever order the tasks finish in."""
    items = [(k, 0.02 * ((7 * k) % 5)) for k in range(12)]
    serial = Executor().map(_square_after, items)
    with executor(client) as ex:
        assert ex.distributed
        assert pmap(_square_after, items) == serial == [k * k for k in range(12)]


def test_stability_map_is_the_same_bit_for_bit(client, monkeypatch):
    """A full map split into blocks of whole rows: each block is one task; the result on two
    workers equals the serial one exactly (the blocks are the same)."""
    from workbench.analysis import maps
    from workbench.analysis.maps import stability_map
    monkeypatch.setattr(maps, "BLOCK_POINTS", 1000)
    monkeypatch.setattr(maps._abscissa_grid, "__defaults__", (1000,))
    p = plants.presets.thesis_baseline()
    fam = {"params": p, "carbody": "lmo"}
    values, speeds = np.linspace(1e6, 8e6, 24), np.linspace(5.0, 150.0, 250)     # 6 blocks of 4 rows
    serial = stability_map(fam, "K_b", values, speeds, mode="full")
    with executor(client):
        dist = stability_map(fam, "K_b", values, speeds, mode="full")
    assert np.array_equal(serial.abscissa, dist.abscissa)


def test_robustness_is_the_same_bit_for_bit(client):
    """Monte Carlo chunks on workers: samples drawn once before the split, so the result is
    the serial one exactly, whatever the chunk size or the number of workers."""
    from workbench import robustness
    p = plants.presets.thesis_baseline()
    kw = dict(speeds=[30.0, 60.0], n_samples=3000, chunk=500, seed=3)
    serial = robustness({"params": p, "carbody": "lmo", "eps": (1, 0, 0)}, **kw)
    with executor(client):
        dist = robustness({"params": p, "carbody": "lmo", "eps": (1, 0, 0)}, **kw)
    assert np.array_equal(serial.max_real_1_s, dist.max_real_1_s)
    assert np.array_equal(serial.min_damping, dist.min_damping)


def test_report_is_byte_identical(client, tmp_path):
    """A study's designs as tasks (plain data in; numbers, Markdown and PNG bytes out), and
    its time-domain runs one task per design × track × speed: the report written on two
    workers equals the serial one byte for byte."""
    from workbench.app.report import write_report
    from workbench.app.study import parse_study
    doc = {"study": {"name": "p", "title": "p", "speeds": ["100 mph"],
                     "sections": ["stability", "ride", "curving", "comparison", "time"]},
           "simulation": {"random": {"duration": "5 s", "warmup": "2 s"}},
           "models": [{"carbody": "lmo", "truck": "rc"}],
           "controllers": [{"type": "none"}, {"type": "relative_steering", "eps": [1.0, 0.0, 0.0]}]}
    study = parse_study(doc, "p")
    write_report(study, tmp_path / "serial", progress=False)
    with distributed.get_task_stream(client) as ts, executor(client):
        write_report(study, tmp_path / "dask", progress=False)
    keys = [str(t["key"]) for t in ts.data]
    assert sum("run_task" in k for k in keys) == 2 * 2 and sum("design_task" in k for k in keys) == 2, keys
    for name in ("report.md", "numbers.json"):
        assert (tmp_path / "serial" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes(), name
    figs = sorted(p.name for p in (tmp_path / "serial" / "figures").iterdir())
    assert figs == sorted(p.name for p in (tmp_path / "dask" / "figures").iterdir())
    for f in figs:
        assert (tmp_path / "serial" / "figures" / f).read_bytes() == (tmp_path / "dask" / "figures" / f).read_bytes()


def _pid(_):
    return os.getpid()


def test_a_worker_killed_mid_run_is_survived():
    """Kill one of two worker processes while its tasks run: they are retried on the other
    (and on the worker the nanny restarts) and the result is complete and the serial one."""
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       silence_logs=50)
    c = distributed.Client(cluster)
    try:
        items = [(k, 0.3) for k in range(10)]
        pids = list(c.run(os.getpid).values())
        futures = c.map(_square_after, items, retries=3, pure=False)
        time.sleep(0.5)                                   # tasks are running on both workers
        os.kill(pids[0], 9)
        got = c.gather(futures)
        assert got == [k * k for k in range(10)]
    finally:
        c.close()
        cluster.close()


def test_unreachable_scheduler_is_one_line(monkeypatch):
    import workbench.parallel as par
    monkeypatch.setattr(par, "CONNECT_TIMEOUT_S", 1.0)
    t0 = time.perf_counter()
    with pytest.raises(ValueError) as e:
        with executor("tcp://127.0.0.1:9"):
            pass
    assert time.perf_counter() - t0 < 15.0
    msg = str(e.value)
    assert "tcp://127.0.0.1:9" in msg and "not reachable within 1 s" in msg and "\n" not in msg


def test_workers_keep_blas_at_one_thread(client):
    for w in worker_threads(Executor(client)):
        assert w["OMP_NUM_THREADS"] == "1" and w["OPENBLAS_NUM_THREADS"] == "1", w


def test_progress_counts_finished_tasks(client, capsys):
    with executor(client) as ex:
        ex.map(_square_after, [(k, 0.0) for k in range(5)], label="t", progress=True)
    err = capsys.readouterr().err
    assert "100.0%" in err


def test_ctrl_c_cancels_the_outstanding_futures(client, monkeypatch):
    """A KeyboardInterrupt while results arrive (raised here by the progress bar at the first
    finished task) reaches the caller, and the tasks not yet finished are cancelled: none is
    left processing on the workers within 5 s."""
    import workbench.parallel as par

    def interrupt(self, n=1):
        raise KeyboardInterrupt
    monkeypatch.setattr(par.Progress, "update", interrupt)
    items = [(k, 0.0 if k == 0 else 3.0) for k in range(6)]
    with pytest.raises(KeyboardInterrupt):
        Executor(client).map(_square_after, items, pure=False)
    t0 = time.perf_counter()
    while any(client.processing().values()) and time.perf_counter() - t0 < 5.0:
        time.sleep(0.1)
    assert not any(client.processing().values())
    assert time.perf_counter() - t0 < 3.0              # cancelled, not run to the end


def _synth_doc(controllers):
    return {"study": {"name": "s", "title": "s", "speeds": ["100 mph"], "sections": ["stability"]},
            "models": [{"carbody": "lmo", "truck": "rc"}], "controllers": controllers}


def test_syntheses_are_tasks_and_the_same_bit_for_bit(client):
    """Each designed controller of a study is synthesised as one task on the workers (the
    task stream shows them), a steering law as a task of a second wave on the base Design
    that came back from the first (pickled by its plain data); the designs that come back —
    controller matrices, names, re-checked facts — equal the serial ones exactly."""
    from workbench.app.study import parse_study
    doc = _synth_doc([{"type": "none"}, {"type": "lqg", "ltr": 0.1, "reduce": 0.02, "washout_hz": 0.05,
                                         "name": "base"},
                      {"type": "h2", "reduce": 0.01}, {"type": "loop_shaping", "sensor": "dphi_rel"},
                      {"type": "steering", "base": "base", "separate": []}])
    serial = parse_study(doc, "s")
    with distributed.get_task_stream(client) as ts, executor(client):
        dist = parse_study(doc, "s")
    ran = [str(t["key"]) for t in ts.data]
    assert sum("synthesis_task" in k for k in ran) == 3 and sum("steering_task" in k for k in ran) == 1, ran
    assert [d.name for d in serial.designs] == [d.name for d in dist.designs]
    for a, b in zip(serial.designs[1:], dist.designs[1:]):
        for v in (30.0, 60.0):                           # (a steering law is scheduled: at two speeds)
            Ka, Kb = a.synthesis.controller, b.synthesis.controller
            Ka, Kb = (Ka.at(v), Kb.at(v)) if hasattr(Ka, "at") else (Ka, Kb)
            for m in "ABCD":
                assert np.array_equal(getattr(Ka, m), getattr(Kb, m)), (a.name, m)
            assert list(Ka.input_labels) == list(Kb.input_labels)
        assert a.synthesis.facts() == b.synthesis.facts()
    assert dist.designs[-1].synthesis.method == "steering"


def test_a_synthesis_error_is_the_first_in_order_serially_and_on_workers(client, monkeypatch):
    """Two tables that cannot be synthesised: the error names the first (its key path), on
    the workers as serially; serially the work stops there (the later synthesis is not run)."""
    from workbench.app import study_synthesis
    from workbench.app.study import StudyError, parse_study
    doc = _synth_doc([{"type": "none"}, {"type": "lqg", "sensors": ["gyro_nowhere"]},
                      {"type": "h2", "sensors": ["accelerometer_nowhere"]}])
    msgs = []
    with executor(client):
        with pytest.raises(StudyError) as e:
            parse_study(doc, "s")
    msgs.append(str(e.value))
    calls = []
    real = study_synthesis.synthesise
    monkeypatch.setattr(study_synthesis, "synthesise", lambda *a, **k: calls.append(a[0]) or real(*a, **k))
    with pytest.raises(StudyError) as e:
        parse_study(doc, "s")
    msgs.append(str(e.value))
    assert msgs[0] == msgs[1] and "controllers[1]" in msgs[0] and "'gyro_nowhere'" in msgs[0], msgs
    assert calls == ["lqg"]


def test_simulate_on_workers_writes_the_serial_files(client, tmp_path):
    """`railwb simulate -o DIR`: one task per design's run; on two workers the metrics and
    every design's CSV equal the serial ones byte for byte."""
    from workbench.app.cli import main
    path = tmp_path / "s.toml"
    path.write_text('[study]\nname = "c"\ntitle = "c"\nspeeds = ["100 mph"]\n[[models]]\ncarbody = "lmo"\n'
                    'truck = "rc"\n[[controllers]]\ntype = "none"\n[[controllers]]\ntype = "relative_steering"\n'
                    'eps = [1.0, 0.0, 0.0]\n[simulation.curve]\nradius = "900 m"\ntransition = "60 m"\narc = "150 m"\n')
    argv = ["simulate", str(path), "--track", "curve", "--speed", "100 mph", "-o"]
    assert main(argv + [str(tmp_path / "serial")]) == 0
    with distributed.get_task_stream(client) as ts, executor(client):
        assert main(argv + [str(tmp_path / "dask")]) == 0
    assert sum("_run_task" in str(t["key"]) for t in ts.data) == 2
    names = sorted(p.name for p in (tmp_path / "serial").iterdir())
    assert len(names) == 3 and names == sorted(p.name for p in (tmp_path / "dask").iterdir())
    for n in names:
        assert (tmp_path / "serial" / n).read_bytes() == (tmp_path / "dask" / n).read_bytes(), n


def test_the_command_runs_blas_on_one_thread_unless_told():
    """`railwb` sets BLAS to one thread before numpy loads (as each dask worker runs), so a
    serial report is the distributed one byte for byte; a value in the environment wins.
    (The command line proper is a stub here: what is checked is the entry point.)"""
    code = ("import os, sys, types\nstub = types.ModuleType('workbench.app.cli')\n"
            "stub.main = lambda argv: print(int('numpy' in sys.modules), os.environ['OPENBLAS_NUM_THREADS'], "
            "os.environ['MKL_NUM_THREADS']) or 0\nsys.modules['workbench.app.cli'] = stub\n"
            "from workbench.app.entry import main\nsys.exit(main([]))\n")
    for given, want in ((None, "0 1 1"), ("2", "0 2 1")):
        env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                                                 "MKL_NUM_THREADS")}
        if given:
            env["OPENBLAS_NUM_THREADS"] = given
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
        assert r.returncode == 0 and r.stdout.split() == want.split(), (r.stdout, r.stderr)


@pytest.mark.parametrize("value", ["0", "-1", "abc", "2.5", "100000"])
def test_a_bad_worker_count_is_one_line_before_any_cluster_starts(monkeypatch, value):
    """RAILWB_WORKERS must be a whole number 1…256 (a negative count made LocalCluster wait
    for ever); the error names the variable and nothing is started."""
    monkeypatch.setenv("RAILWB_WORKERS", value)
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"RAILWB_WORKERS = .*expected a whole number of local workers 1…256"):
        with executor("local"):
            pass
    assert time.perf_counter() - t0 < 5.0


def test_a_service_that_is_not_a_scheduler_is_one_line_within_the_timeout(monkeypatch):
    """Something that accepts the connection and never answers (a dashboard's port, any
    other service): one line naming the address after the hard time limit, not a hang."""
    import socket
    import threading
    import workbench.parallel as par
    monkeypatch.setattr(par, "CONNECT_TIMEOUT_S", 1.0)
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    held = []
    threading.Thread(target=lambda: held.append(srv.accept()), daemon=True).start()
    addr = f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    t0 = time.perf_counter()
    try:
        with pytest.raises(ValueError) as e:
            with executor(addr):
                pass
    finally:
        srv.close()
    assert time.perf_counter() - t0 < 8.0
    msg = str(e.value)
    assert addr in msg and "\n" not in msg and ("no dask scheduler answered within 1 s" in msg
                                                 or "did not answer as a dask scheduler" in msg), msg


def _worker_state():
    import signal

    import dask
    return {"sigint_ignored": signal.getsignal(signal.SIGINT) == signal.SIG_IGN,
            "profile": dask.config.get("distributed.worker.profile.enabled"),
            "blas": os.environ.get("OPENBLAS_NUM_THREADS")}


def test_the_workbench_s_own_local_workers(monkeypatch):
    """``--scheduler local``'s workers: as many as RAILWB_WORKERS says, SIGINT ignored (a
    terminal's Ctrl-C is the workbench process's to handle, which closes them), no dask
    profiler, BLAS on one thread."""
    monkeypatch.setenv("RAILWB_WORKERS", "1")
    with executor("local") as ex:
        states = list(ex.client.run(_worker_state).values())
    assert states == [{"sigint_ignored": True, "profile": False, "blas": "1"}]


def test_a_scheduler_without_workers_is_said():
    """A scheduler with no workers (yet): the tasks would wait silently, so it is said once,
    naming the address."""
    cluster = distributed.LocalCluster(n_workers=0, processes=True, dashboard_address=":0", silence_logs=50)
    try:
        with pytest.warns(RuntimeWarning, match=f"scheduler {cluster.scheduler_address} has no workers yet"):
            with executor(cluster.scheduler_address):
                pass
    finally:
        cluster.close()

