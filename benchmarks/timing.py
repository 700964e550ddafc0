"""Wall-clock timing shared by the benchmarks."""
import time


def best(fn, repeat=3):
    """Best of ``repeat`` wall-clock runs (s) and the last result: the usual guard against a
    busy machine."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out
