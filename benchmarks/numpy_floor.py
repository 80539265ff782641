"""What a photon bounce costs in NumPy (docs/performance.md, "What goals 1, 3 and 4 are up
against").

Prints the price of one NumPy pass in ns per element (float64, one core): on a (512, 32) block
that stays in the cache, as the brute-force kernel sees its (rays, triangles) blocks, and on
250 000 values, as the tracer sees a batch of photons. Then the Cornell global pass of 250 000
photons: its bounces per CPU second, and, under the profiler, how much of it is
``TriangleSet.intersect`` and how much everything else.

    python benchmarks/numpy_floor.py
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import cProfile  # noqa: E402
import pstats  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402


def ns_per_element(fn, n_elements, calls):
    """Median over five runs of ``calls`` calls of ``fn``, in CPU ns per element."""
    fn()
    runs = []
    for _ in range(5):
        start = time.process_time()
        for _ in range(calls):
            fn()
        runs.append((time.process_time() - start) / calls / n_elements * 1e9)
    return float(np.median(runs))


def pass_prices(seed=0):
    rng = np.random.default_rng(seed)
    table = {}
    for shape, label in (((512, 32), "(512, 32) block, in cache"), ((250_000,), "250 000 values")):
        a, b = rng.random(shape), rng.random(shape) + 0.5
        out, ok, other = np.empty(shape), np.empty(shape, bool), rng.random(shape) > 0.5
        n = a.size
        calls = 400 if n < 20_000 else 20
        ops = {
            "divide": lambda: np.divide(a, b, out=out),
            "multiply": lambda: np.multiply(a, b, out=out),
            "add": lambda: np.add(a, b, out=out),
            "compare": lambda: np.greater(a, 0.5, out=ok),
            "and": lambda: np.logical_and(ok, other, out=ok),
            "where": lambda: np.where(ok, a, np.inf),
        }
        if len(shape) == 2:
            ops["argmin over rows of 32"] = lambda: a.argmin(axis=1)
        else:
            idx = rng.integers(0, n, n)
            ops["gather a[idx]"] = lambda: a.take(idx)
            ops["sqrt"] = lambda: np.sqrt(a, out=out)
        table[label] = {name: ns_per_element(fn, n, calls) for name, fn in ops.items()}
    return table


def cornell_pass(n_photons=250_000):
    from photonlab.geometry import scene_geometry
    from photonlab.scenes import load_scene
    from photonlab.tracer import trace_photons

    scene = load_scene("cornell")
    scene_geometry(scene)
    trace_photons(scene, 2000, rng=0)
    runs = []
    for i in range(5):
        start = time.process_time()
        maps = trace_photons(scene, n_photons, 0, rng=i + 1)
        runs.append(time.process_time() - start)
    cpu = float(np.median(runs))
    profile = cProfile.Profile(time.process_time)
    profile.enable()
    trace_photons(scene, n_photons, 0, rng=1)
    profile.disable()
    stats = pstats.Stats(profile)
    kernel = sum(v[3] for k, v in stats.stats.items() if k[2] == "intersect" and k[0].endswith("triangles.py"))
    return maps, cpu, stats.total_tt, kernel


def main():
    print("NumPy passes, CPU ns per element (median of 5), float64:")
    for label, row in pass_prices().items():
        print(f"  {label}: " + ", ".join(f"{k} {v:.2f}" for k, v in row.items()))
    maps, cpu, total, kernel = cornell_pass()
    print(f"Cornell global pass, 250 000 photons: {maps.bounces} bounces, {maps.rays} rays, median {cpu:.3f} CPU s, "
          f"{maps.bounces / cpu / 1e6:.2f} M bounces/s, {cpu / maps.bounces * 1e9:.0f} ns per bounce")
    print(f"  under the profiler: {total:.3f} s, of which TriangleSet.intersect {kernel:.3f} s "
          f"({kernel / total:.0%}): {kernel / maps.rays * 1e9:.0f} ns per ray, "
          f"{(total - kernel) / maps.bounces * 1e9:.0f} ns per bounce for everything else")


if __name__ == "__main__":
    main()
