"""Issue 15's goals measured in one run, each against its comparator: ``photonlab bench goals``
(or plain ``photonlab bench``).

=====  =====================================================  ==================================
goal   photonlab's figure                                     comparator
=====  =====================================================  ==================================
1      ``trace box --global 200000 --caustic 50000``, the     ``benchmarks/c/cornell_trace.c``,
       ``.npz`` written, whole process                        250 000 Cornell photons, whole process
2      bytes per stored photon, ``.npz`` and ``PhotonMap``    Jensen's 20-byte photon
3      Cornell global pass, bounces per CPU second            the C tracer's
4      ``render fractal_box`` at 64², whole process; the      ``render box`` at 64²;
       BVH's cost per ray                                     log(triangles)
5      ``render box`` at 512², whole process; its error at    15 s; Mitsuba 3's scalar path
       equal time                                             tracer at equal time
=====  =====================================================  ==================================

Whole-process figures run the real command line (``python -m photonlab``, this package's
code) and the C program as subprocesses, one after the other in turns so that a change of
the machine's load falls on both; each is the median of three runs (one with ``--quick``),
the renders' a single run each. "Per core" figures are
CPU seconds (``time.process_time``, ``clock()`` in C) so that other jobs on a shared machine
do not count. The C tracer is compiled at bench time with ``cc -O2`` into a temporary folder;
without a C compiler, or without Mitsuba (``pip install "photonlab[bench]"``), those
comparisons are skipped with a message and the rest is measured.

:func:`goal_rows` turns the measurements into the table's rows (printed by
:func:`photonlab.bench.format_goals`) and :func:`format_details` the lines under it; both are
pure, so the tests check them without timing anything.
"""

from __future__ import annotations

import compileall
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
C_SOURCE = ROOT / "benchmarks" / "c" / "cornell_trace.c"

#: Jensen's photon (Realistic Image Synthesis Using Photon Mapping, 2001): float32 position
#: (12 bytes), RGBE power (4), quantised θ and φ (2), flags (2).
JENSEN_PHOTON_BYTES = 20

#: Bytes of an ``.npz`` that are no photon's: its fixed arrays (format, scene, units, counts;
#: about 3 kB) and the zip's headers.
FILE_HEADERS = 4096

#: Photons of goal 1 and 3: the Box's maps, and the C tracer's stored photons.
BOX_GLOBAL, BOX_CAUSTIC, C_PHOTONS = 200_000, 50_000, 250_000


@dataclass
class Row:
    """One line of the goals table. ``met`` is None where the comparison was skipped."""

    goal: str
    what: str
    ours: str
    theirs: str
    ratio: float | None
    target: str
    met: bool | None
    note: str = ""


def machine_info():
    """CPU model (``/proc/cpuinfo``), cores, usable cores, load, NumPy and Python versions."""
    import platform

    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return {"cpu": model, "cores": os.cpu_count(), "usable_cores": usable, "load": load,
            "numpy": np.__version__, "python": platform.python_version(), "date": time.strftime("%Y-%m-%d %H:%M")}


# ---------------------------------------------------------------- the C comparator

def compile_c_tracer(workdir, source=C_SOURCE, compiler=None):
    """``cc -O2`` the C tracer into ``workdir``.

    Returns
    -------
    exe : Path or None
    why : str or None
        Why there is no executable (no compiler on PATH, no source, the compiler failed).
    """
    cc = compiler or os.environ.get("CC") or "cc"
    found = shutil.which(cc)
    if found is None:
        return None, f"skipped: no C compiler ({cc!r}) on PATH; install one (e.g. apt-get install gcc) to compare"
    if not Path(source).is_file():
        return None, f"skipped: {source} not found (the C tracer lives in a source checkout's benchmarks/c/)"
    exe = Path(workdir) / "cornell_trace"
    done = subprocess.run([found, "-O2", "-o", str(exe), str(source), "-lm"], capture_output=True, text=True)
    if done.returncode != 0:
        return None, f"skipped: {cc} -O2 failed: {done.stderr.strip()[:300]}"
    return exe, None


def parse_key_values(text):
    """``key=value`` lines as a dict of floats (the C tracer's output)."""
    out = {}
    for line in text.splitlines():
        key, sep, value = line.partition("=")
        if sep:
            out[key.strip()] = float(value)
    return out


def _timed_process(cmd, env=None):
    """Run ``cmd``; its wall seconds, CPU seconds (user + system) and standard output."""
    before = os.times()
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = os.times()
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({done.returncode}): {done.stderr.strip()[-500:]}")
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    return wall, cpu, done.stdout


def cli_command(*args):
    """``python -m photonlab ARGS`` for this very package (not whatever is installed)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [p for p in [env.get("PYTHONPATH")] if p])
    return [sys.executable, "-m", "photonlab", *map(str, args)], env


def _note(progress, text):
    if progress:
        print(text, file=sys.stderr, flush=True)


# ---------------------------------------------------------------- measurements

def measure_trace(workdir, exe, repeats, progress):
    """Goals 1 and 2 (on disk): whole-process trace of the Box and of the C tracer, in turns."""
    out = workdir / "box.npz"
    # The C tracer is compiled before it is timed; so is photonlab, to bytecode, as every
    # installed Python package is (pip compiles it on install). Run from a source tree with
    # PYTHONDONTWRITEBYTECODE set, as here, each run would compile 0.1 s of modules anew.
    compileall.compile_dir(str(ROOT / "photonlab"), quiet=1)
    cmd, env = cli_command("trace", "box", "--global", BOX_GLOBAL, "--caustic", BOX_CAUSTIC, "--out", out, "--quiet")
    ours, ours_cpu, theirs, theirs_cpu, c_runs = [], [], [], [], []
    for i in range(repeats):
        if exe is not None:
            wall, cpu, figures = run_c_tracer(workdir, exe, i, repeats, progress)
            theirs.append(wall)
            theirs_cpu.append(cpu)
            c_runs.append(figures)
        _note(progress, f"goal 1: photonlab trace box (run {i + 1} of {repeats})")
        out.unlink(missing_ok=True)
        wall, cpu, _ = _timed_process(cmd, env)
        ours.append(wall)
        ours_cpu.append(cpu)
    m = {"trace_box_s": statistics.median(ours), "trace_box_cpu_s": statistics.median(ours_cpu),
         "trace_box_runs": ours, "npz_bytes": out.stat().st_size, "npz_photons": BOX_GLOBAL + BOX_CAUSTIC,
         "npz_bytes_per_photon": out.stat().st_size / (BOX_GLOBAL + BOX_CAUSTIC)}
    if exe is not None:
        m.update(c_summary(theirs, theirs_cpu, c_runs))
    return m


def c_summary(walls, cpus, figures):
    """The C tracer's figures from its runs: median wall and CPU seconds, and each run's."""
    return {"c_trace_s": statistics.median(walls), "c_trace_cpu_s": statistics.median(cpus), "c_trace_runs": walls,
            "c_runs": figures}


def run_c_tracer(workdir, exe, i, repeats, progress):
    """Run ``i`` of the C tracer on 250 000 Cornell photons: wall and CPU seconds of the
    whole process, and the figures it prints."""
    _note(progress, f"C tracer, {C_PHOTONS} Cornell photons (run {i + 1} of {repeats})")
    wall, cpu, text = _timed_process([str(exe), str(C_PHOTONS), str(i + 1), str(workdir / "c.bin")])
    return wall, cpu, parse_key_values(text)


def map_bytes_per_photon(photons):
    """Bytes per photon of every array an object holds as an attribute: a ``PhotonMap``'s
    photons (whatever their layout), or the tracer's ``StoredPhotons``."""
    arrays = [a for a in vars(photons).values() if isinstance(a, np.ndarray)]
    return sum(a.nbytes for a in arrays) / max(len(photons), 1)


def tree_bytes_per_photon(photon_map):
    """Bytes per photon of the arrays of a ``PhotonMap``'s search tree that scale with the
    photons (cKDTree's ``data`` and ``indices``, or the NumPy tree's arrays)."""
    tree = photon_map.tree
    names = ("data", "indices") if hasattr(tree, "indices") else tuple(getattr(tree, "__dict__", {}))
    arrays = [getattr(tree, a) for a in names if isinstance(getattr(tree, a, None), np.ndarray)]
    return sum(a.nbytes for a in arrays) / max(len(photon_map), 1)


def measure_cornell(repeats, progress):
    """Goal 3 (and 2 in memory): our Cornell global pass of 250 000 photons in this process,
    CPU seconds per run; its per-photon statistics for the comparison with the C tracer."""
    from .geometry import scene_geometry
    from .photonmap import PhotonMap
    from .scenes import load_scene
    from .tracer import trace_photons

    scene = load_scene("cornell")
    scene_geometry(scene)
    trace_photons(scene, 2000, rng=0)
    runs = []
    for i in range(repeats):
        _note(progress, f"goal 3: photonlab's Cornell global pass, {C_PHOTONS} photons (run {i + 1} of {repeats})")
        t0 = time.process_time()
        maps = trace_photons(scene, C_PHOTONS, 0, rng=i + 1)
        runs.append((time.process_time() - t0, maps))
    cpu = statistics.median(r[0] for r in runs)
    maps = runs[0][1]
    g = maps.global_map
    flux = sum(light.flux for light in scene.lights)
    # The map the renderer searches, built as the renderer builds it (normals and objects kept).
    photon_map = PhotonMap(g.position, g.direction, g.power, normal=g.normal, surface=g.surface)
    return {"cornell_bounces_per_cpu_s": statistics.median(r[1].bounces / r[0] for r in runs),
            "cornell_cpu_s": cpu,
            # Every Cornell surface is diffuse: each hit is stored, so stored / emitted is the
            # mean number of bounces per emitted photon.
            "cornell_bounces_per_photon": len(g) / g.emitted,
            "cornell_stored_power": np.asarray(g.power.sum(axis=0) / flux),
            "map_bytes_per_photon": map_bytes_per_photon(photon_map),
            "tree_bytes_per_photon": tree_bytes_per_photon(photon_map),
            "stored_bytes_per_photon": map_bytes_per_photon(g)}


def measure_renders(workdir, repeats, progress, fractal=True, box512=True):
    """Goals 4 and 5 (time): whole-process renders of the fractal box and the Box at 64²
    (``fractal``), and the Box at 512² (``box512``: four terms, the machine's cores)."""
    runs = {"fractal64": [], "box64": [], "box512": []}
    cpu = {k: [] for k in runs}
    cache = {}
    jobs = ([("box64", ("box", 64)), ("fractal64", ("fractal_box", 64))] if fractal else []) + \
        ([("box512", ("box", 512))] if box512 else [])
    for i in range(repeats):
        for key, (name, size) in jobs:
            _note(progress, f"goal {4 if size == 64 else 5}: photonlab render {name} at {size}x{size} "
                            f"(run {i + 1} of {repeats})")
            cmd, env = cli_command("render", name, "--width", size, "--height", size, "--quiet",
                                   "--out", workdir / f"{key}_{i}.png")
            wall, seconds, out = _timed_process(cmd, env)
            runs[key].append(wall)
            cpu[key].append(seconds)
            cache[key] = render_cache_figures(out)
    return {**{f"render_{k}_s": statistics.median(v) for k, v in runs.items() if v},
            **{f"render_{k}_cpu_s": statistics.median(v) for k, v in cpu.items() if v},
            **{f"render_{k}_{name}": value for k, c in cache.items() for name, value in c.items()}}


def render_cache_figures(text):
    """The irradiance cache's records and the indirect term's seconds (summed over the workers), from what
    ``photonlab render`` prints (``{}`` for what it did not print).

    Goal 4's ratio is the product of two: how many records each image needs (a gather of
    ``gather_rays`` rays each), and what a record costs. They are printed apart, because
    they call for different remedies (the cache's criteria, the ray casting).
    """
    found = {}
    m = re.search(r"irradiance cache: (\d+) records", text)
    if m:
        found["records"] = int(m.group(1))
    m = re.search(r"^\s*indirect\s+([0-9.]+) s\s*$", text, re.M)
    if m:
        found["indirect_s"] = float(m.group(1))
    return found


def measure_bvh(quick, progress):
    """Goal 4 (BVH): cost per closest-hit ray from 1 000 to 100 000 triangles, timed in turns."""
    from .geometry.bench_accel import bvh_cost_growth

    _note(progress, "goal 4: BVH queries on meshes of 1 000 to 100 000 triangles, in turns")
    m = bvh_cost_growth(n_rays=20_000 if quick else 100_000, rounds=5 if quick else 9)
    return {"bvh_cost_growth": m["growth"], "bvh_log_ratio": m["log_ratio"], "bvh_triangles": m["triangles"],
            "bvh_rounds": m["rounds"]}


def measure_equal_time(workdir, progress, reference=None):
    """Goal 5 (error): the Box by photonlab (whole process, four terms, default settings) at
    the reference's size, then Mitsuba's scalar path tracer (whole process) for that same
    wall time; each image's relative RMSE against the reference, its own noise taken out."""
    from .bench_mitsuba import REFERENCE, load_reference, relative_rmse

    ref = load_reference(reference or REFERENCE)
    size = ref["image"].shape[0]
    ours_img = workdir / "box_ref_size.npy"
    cmd, env = cli_command("render", "box", "--width", size, "--height", size, "--quiet",
                           "--out", workdir / "box_ref_size.png", "--hdr", ours_img)
    _note(progress, f"goal 5: photonlab render box at {size}x{size} (the reference's size)")
    ours_s = _timed_process(cmd, env)[0]
    theirs_img = workdir / "mitsuba.npy"
    mcmd = [sys.executable, "-m", "photonlab.bench_mitsuba", "render", "--size", str(size), "--out", str(theirs_img)]
    _note(progress, f"goal 5: Mitsuba 3 ({ref.get('variant', 'scalar_rgb')}) for the same {ours_s:.1f} s")
    # The deadline is set as the process starts: its start, imports and scene count.
    t0 = time.time()
    theirs_s, _, text = _timed_process(mcmd + ["--deadline", str(t0 + ours_s)], env)
    import json

    spp = json.loads(text.strip().splitlines()[-1])["spp"]
    ours, theirs = np.load(ours_img), np.load(theirs_img)
    return {"error_size": size, "error_ours_s": ours_s, "error_theirs_s": theirs_s, "error_theirs_spp": spp,
            "error_ours": relative_rmse(ours, ref["image"], ref["variance"]),
            "error_theirs": relative_rmse(theirs, ref["image"], ref["variance"]),
            "error_ours_raw": relative_rmse(ours, ref["image"]),
            "error_theirs_raw": relative_rmse(theirs, ref["image"]),
            "reference_noise": float(np.sqrt(np.mean(ref["variance"])) / np.mean(ref["image"])),
            "reference_spp": ref["spp"]}


def measure_goals(goals=(1, 2, 3, 4, 5), quick=False, progress=True, workdir=None):
    """Measure every goal asked for; what cannot be compared is recorded in ``skipped``.

    Returns
    -------
    dict
        The figures (see :func:`goal_rows` for the keys), ``skipped`` {goal: message} and
        ``machine`` (:func:`machine_info`).
    """
    from .bench_mitsuba import MISSING, REFERENCE, mitsuba_or_none

    repeats = 1 if quick else 3
    m = {"machine": machine_info(), "skipped": {}, "repeats": repeats, "goals": tuple(goals)}
    shown = set()

    def update(figures):
        # Each row on stderr as soon as it is measured: a long run stopped early keeps them.
        m.update(figures)
        for r in goal_rows(m):
            if (r.goal, r.what) not in shown:
                shown.add((r.goal, r.what))
                ratio = "" if r.ratio is None else f", ratio {r.ratio:.2f}"
                _note(progress, f"  goal {r.goal}, {r.what}: {r.ours} against {r.theirs}{ratio}")

    with tempfile.TemporaryDirectory(prefix="photonlab-bench-") as tmp:
        work = Path(workdir or tmp)
        exe = None
        if {1, 3} & set(goals):
            exe, why = compile_c_tracer(work)
            if why:
                m["skipped"]["c"] = why
                _note(progress, why)
        if {1, 2} & set(goals):
            update(measure_trace(work, exe if {1, 3} & set(goals) else None, repeats, progress))
        elif exe is not None:
            # Goal 3 alone still compares with the C tracer's bounces per CPU second.
            walls, cpus, figures = zip(*(run_c_tracer(work, exe, i, repeats, progress) for i in range(repeats)))
            update(c_summary(list(walls), list(cpus), list(figures)))
        if {2, 3} & set(goals):
            update(measure_cornell(repeats, progress))
        if 4 in goals or 5 in goals:
            # Renders take minutes each on a shared machine: one run of each, in turns.
            update(measure_renders(work, 1, progress, fractal=4 in goals, box512=5 in goals))
        if 4 in goals:
            update(measure_bvh(quick, progress))
        if 5 in goals:
            if mitsuba_or_none() is None:
                m["skipped"]["mitsuba"] = f"skipped: {MISSING}"
            elif not REFERENCE.is_file():
                m["skipped"]["mitsuba"] = f"skipped: no reference image {REFERENCE} (a source checkout has it)"
            else:
                update(measure_equal_time(work, progress))
            if "mitsuba" in m["skipped"]:
                _note(progress, m["skipped"]["mitsuba"])
    return m


# ---------------------------------------------------------------- the table

def _fmt_rate(x):
    return f"{x / 1e6:.2f} M/s"


def goal_rows(m):
    """The table's rows from :func:`measure_goals`'s figures (pure: no timing here).

    Returns
    -------
    list of Row
    """
    rows, skipped = [], m.get("skipped", {})
    c_why = skipped.get("c", "skipped: the C tracer did not run")
    if "trace_box_s" in m:
        ours = m["trace_box_s"]
        if "c_trace_s" in m:
            ratio = ours / m["c_trace_s"]
            rows.append(Row("1", "trace box 200k+50k, .npz written, whole process", f"{ours:.2f} s",
                            f"C {C_PHOTONS // 1000}k Cornell {m['c_trace_s']:.2f} s", ratio, "ratio <= 2", ratio <= 2))
        else:
            rows.append(Row("1", "trace box 200k+50k, .npz written, whole process", f"{ours:.2f} s", c_why, None,
                            "ratio <= 2", None))
    for key, what in (("npz_bytes_per_photon", "bytes per photon on disk (.npz)"),
                      ("map_bytes_per_photon", "bytes per photon in the maps (PhotonMap)")):
        if key in m:
            b = m[key]
            # The file's few fixed arrays (format, scene, counts) are no photon's bytes.
            met = m["npz_bytes"] <= 24 * m["npz_photons"] + FILE_HEADERS if key.startswith("npz") else b <= 24
            rows.append(Row("2", what, f"{b:.2f} B", f"Jensen {JENSEN_PHOTON_BYTES} B", b / JENSEN_PHOTON_BYTES,
                            "<= 24 B", met))
    if "cornell_bounces_per_cpu_s" in m:
        ours = m["cornell_bounces_per_cpu_s"]
        if m.get("c_runs"):
            theirs = statistics.median(r["bounces"] / r["cpu_seconds"] for r in m["c_runs"])
            rows.append(Row("3", "Cornell bounces per CPU second", _fmt_rate(ours), f"C {_fmt_rate(theirs)}",
                            ours / theirs, ">= 2 M/s", ours >= 2e6))
        else:
            rows.append(Row("3", "Cornell bounces per CPU second", _fmt_rate(ours), c_why, None, ">= 2 M/s",
                            ours >= 2e6))
    if "render_fractal64_s" in m:
        ratio = m["render_fractal64_s"] / m["render_box64_s"]
        rows.append(Row("4", "render fractal_box 64x64, whole process", f"{m['render_fractal64_s']:.1f} s",
                        f"box 64x64 {m['render_box64_s']:.1f} s", ratio, "ratio <= 2", ratio <= 2))
    if "bvh_cost_growth" in m:
        a, b = m["bvh_triangles"]
        ratio = m["bvh_cost_growth"] / m["bvh_log_ratio"]
        rows.append(Row("4", f"BVH cost per ray, {a:,} -> {b:,} triangles", f"x{m['bvh_cost_growth']:.2f}",
                        f"log ratio x{m['bvh_log_ratio']:.2f}", ratio, "ratio <= 1", ratio <= 1))
    if "render_box512_s" in m:
        t = m["render_box512_s"]
        rows.append(Row("5", "render box 512x512, four terms, whole process", f"{t:.1f} s", "-", t / 15, "< 15 s",
                        t < 15))
    if "error_ours" in m:
        ratio = m["error_ours"] / m["error_theirs"] if m["error_theirs"] > 0 else float("inf")
        n = m["error_size"]
        rows.append(Row("5", f"rel. RMSE vs reference, {n}x{n}, equal wall time", f"{m['error_ours']:.4f}",
                        f"Mitsuba {m['error_theirs']:.4f}", ratio, "ratio <= 0.5", ratio <= 0.5))
    elif 5 in m.get("goals", ()) and "mitsuba" in skipped:
        rows.append(Row("5", "rel. RMSE vs reference, equal wall time", "-", skipped["mitsuba"], None, "ratio <= 0.5",
                        None))
    goals = m.get("goals", (1, 2, 3, 4, 5))
    return [r for r in rows if int(r.goal) in goals]


def _met(value):
    return {True: "met", False: "NOT met", None: "skipped"}[value]


#: The goals table's columns for :func:`photonlab.bench.format_table` (``left=4``: the text
#: columns aligned left): goal, what, ours, comparator, ratio, target, met.
GOAL_COLUMNS = [("goal", "goal", "s"), ("what", "what", "s"), ("ours", "photonlab", "s"),
                ("theirs", "comparator", "s"), ("ratio", "ratio", lambda v: "-" if v is None else f"{v:.2f}"),
                ("target", "target", "s"), ("met", "met", _met)]


def format_details(m):
    """The lines under the table: the machine, the C tracer checked against ours, the times
    behind the equal-time comparison."""
    mi = m["machine"]
    lines = [f"machine: {mi['cpu']}, {mi['cores']} cores ({mi['usable_cores']} usable), load "
             f"{', '.join(f'{x:.1f}' for x in mi['load'])} at the start; numpy {mi['numpy']}, python {mi['python']}; "
             f"{mi['date']}; traces are medians of {m['repeats']} run(s), renders one run each"]
    if m.get("c_runs") and "cornell_bounces_per_photon" in m:
        c = m["c_runs"][0]
        se_b = c["bounces_per_photon_se"] * np.sqrt(2)
        lines.append(f"C tracer checked on the Cornell box (photonlab vs C, {C_PHOTONS} photons each): bounces per "
                     f"emitted photon {m['cornell_bounces_per_photon']:.4f} vs {c['bounces_per_photon']:.4f} "
                     f"({(m['cornell_bounces_per_photon'] - c['bounces_per_photon']) / se_b:+.1f} sigma)")
        for i, ch in enumerate("rgb"):
            ours, theirs = m["cornell_stored_power"][i], c[f"stored_power_{ch}"]
            lines.append(f"  stored power per emitted photon over the light's flux, {ch}: {ours:.4f} vs {theirs:.4f} "
                         f"({(ours - theirs) / (c[f'stored_power_{ch}_se'] * np.sqrt(2)):+.1f} sigma)")
        lines.append(f"  C tracer: {c['bounces']:.0f} bounces in {c['cpu_seconds']:.3f} CPU s "
                     f"({c['seconds']:.3f} s wall) tracing; whole process {m['c_trace_s']:.3f} s with its 36-byte "
                     "photons written")
    if "c_trace_cpu_s" in m and "trace_box_cpu_s" in m and 1 in m.get("goals", (1,)):
        lines.append(f"goal 1 in CPU seconds (what other jobs on the machine do not inflate): photonlab "
                     f"{m['trace_box_cpu_s']:.2f} s, C {m['c_trace_cpu_s']:.2f} s, ratio "
                     f"{m['trace_box_cpu_s'] / m['c_trace_cpu_s']:.2f}")
    if "tree_bytes_per_photon" in m:
        lines.append(f"goal 2: a PhotonMap's photons {m['map_bytes_per_photon']:.1f} B each, its search tree "
                     f"{m['tree_bytes_per_photon']:.1f} B more per photon (positions and indices); the tracer's "
                     f"StoredPhotons, which the maps are built from, {m['stored_bytes_per_photon']:.1f} B")
    names = {"box64": "box 64x64", "fractal64": "fractal_box 64x64", "box512": "box 512x512"}
    renders = [f"{name} {m[f'render_{k}_cpu_s']:.1f} s" for k, name in names.items() if f"render_{k}_cpu_s" in m]
    if renders:
        lines.append("renders in CPU seconds, all their processes: " + ", ".join(renders))
    rec = {k: m.get(f"render_{k}_records", 0) for k in ("box64", "fractal64")}
    if all(rec.values()) and all(f"render_{k}_indirect_s" in m for k in rec):
        per = {k: m[f"render_{k}_indirect_s"] / rec[k] * 1e3 for k in rec}
        lines.append(f"goal 4 taken apart: irradiance-cache records fractal_box {rec['fractal64']} against box "
                     f"{rec['box64']} (x{rec['fractal64'] / rec['box64']:.2f}); the indirect term's time per record, "
                     f"summed over the workers, {per['fractal64']:.2f} ms against {per['box64']:.2f} ms "
                     f"(x{per['fractal64'] / max(per['box64'], 1e-9):.2f})")
    if m.get("bvh_rounds"):
        lines.append("goal 4's BVH row, each round's ratio (one query on each mesh, back to back, CPU seconds): "
                     + ", ".join(f"x{r:.2f}" for r in m["bvh_rounds"]) + "; the row takes their median")
    if "error_ours" in m:
        lines.append(f"equal time: photonlab {m['error_ours_s']:.1f} s (default settings at {m['error_size']}x"
                     f"{m['error_size']}), Mitsuba {m['error_theirs_s']:.1f} s ({m['error_theirs_spp']} spp); "
                     f"reference {m['reference_spp']} spp, its own noise taken out of both errors")
        if "error_ours_raw" in m:
            lines.append(f"  the reference's own noise: relative RMSE {m['reference_noise']:.4f}; "
                         "errors with it left in: "
                         f"photonlab {m['error_ours_raw']:.4f}, Mitsuba {m['error_theirs_raw']:.4f}")
    for why in m.get("skipped", {}).values():
        lines.append(why)
    return "\n".join(lines)
