"""photonlab bench goals: the table from given figures, and the skips (nothing is timed here)."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from photonlab.bench import format_goals
from photonlab.bench_goals import compile_c_tracer, format_details, goal_rows, parse_key_values

C_SOURCE = Path(__file__).resolve().parent.parent / "benchmarks" / "c" / "cornell_trace.c"

C_RUN = {"stored": 250000, "emitted": 134515, "bounces": 250003, "rays": 298152, "seconds": 0.5, "cpu_seconds": 0.2,
         "bounces_per_photon": 1.8586, "bounces_per_photon_se": 0.005, "stored_power_r": 1.65,
         "stored_power_r_se": 0.004, "stored_power_g": 1.53, "stored_power_g_se": 0.004, "stored_power_b": 1.31,
         "stored_power_b_se": 0.003}
MACHINE = {"cpu": "Test CPU", "cores": 2, "usable_cores": 2, "load": (1.0, 1.0, 1.0), "numpy": "2.0",
           "python": "3.11", "date": "2026-01-01 00:00"}


def figures(**changes):
    m = {"machine": MACHINE, "skipped": {}, "repeats": 3, "goals": (1, 2, 3, 4, 5),
         "trace_box_s": 1.2, "trace_box_cpu_s": 1.1, "c_trace_s": 0.4, "c_trace_cpu_s": 0.25, "c_runs": [C_RUN],
         "npz_bytes_per_photon": 46.6, "npz_bytes": 11_650_000, "npz_photons": 250_000,
         "map_bytes_per_photon": 20.0, "tree_bytes_per_photon": 32.0,
         "stored_bytes_per_photon": 108.0,
         "cornell_bounces_per_cpu_s": 2.5e6, "cornell_bounces_per_photon": 1.86,
         "cornell_stored_power": np.array([1.65, 1.53, 1.31]),
         "render_box64_s": 5.0, "render_fractal64_s": 12.0, "render_box512_s": 14.0,
         "bvh_cost_growth": 1.5, "bvh_log_ratio": 1.67, "bvh_triangles": (1000, 100000),
         "error_ours": 0.05, "error_theirs": 0.2, "error_size": 256, "error_ours_s": 20.0, "error_theirs_s": 20.5,
         "error_theirs_spp": 40, "reference_spp": 2048}
    m.update(changes)
    return m


def test_goal_rows_ratios_and_verdicts():
    rows = {(r.goal, r.what.split(",")[0]): r for r in goal_rows(figures())}
    trace = rows[("1", "trace box 200k+50k")]
    assert trace.ratio == pytest.approx(3.0) and trace.met is False
    assert rows[("2", "bytes per photon on disk (.npz)")].met is False
    assert rows[("2", "bytes per photon in the maps (PhotonMap)")].met is True
    bounces = rows[("3", "Cornell bounces per CPU second")]
    assert bounces.ratio == pytest.approx(2.5e6 / (250003 / 0.2)) and bounces.met is True
    assert rows[("4", "render fractal_box 64x64")].ratio == pytest.approx(2.4)
    assert rows[("4", "BVH cost per ray")].met is True
    assert rows[("5", "render box 512x512")].met is True
    assert rows[("5", "rel. RMSE vs reference")].ratio == pytest.approx(0.25)
    assert all(r.met is not None for r in rows.values())


def test_the_table_is_one_aligned_table_with_the_details_under_it():
    text = format_goals(goal_rows(figures()))
    lines = text.splitlines()
    assert lines[0].split()[:2] == ["goal", "what"] and set(lines[1]) <= {"-", " "}
    assert len({len(line) for line in lines}) == 1
    assert len(lines) == 2 + 8 and "NOT met" in text and " met" in text
    details = format_details(figures())
    assert "Test CPU, 2 cores" in details and "1.8600 vs 1.8586 (+0.2 sigma)" in details
    assert "ratio 4.40" in details  # goal 1 in CPU seconds
    assert "search tree 32.0 B" in details


def test_a_file_of_24_byte_photons_meets_goal_2_despite_its_headers():
    m = figures(npz_bytes=24 * 250_000 + 3020, npz_bytes_per_photon=(24 * 250_000 + 3020) / 250_000)
    disk = next(r for r in goal_rows(m) if r.what.startswith("bytes per photon on disk"))
    assert disk.met is True and disk.ours == "24.01 B"


def test_only_the_goals_asked_for_are_rows():
    assert {r.goal for r in goal_rows(figures(goals=(2, 3)))} == {"2", "3"}


def test_skipped_comparators_say_why_and_are_neither_met_nor_not():
    why_c, why_mi = "skipped: no C compiler ('cc') on PATH", 'skipped: Mitsuba 3 is not installed: pip install "x"'
    m = figures(skipped={"c": why_c, "mitsuba": why_mi})
    for key in ("c_trace_s", "c_trace_cpu_s", "c_runs", "error_ours", "error_theirs"):
        del m[key]
    rows = goal_rows(m)
    skipped = [r for r in rows if r.met is None]
    assert [r.goal for r in skipped] == ["1", "5"] and skipped[0].theirs == why_c and skipped[1].theirs == why_mi
    # Goal 3 still has our figure and its own target without the comparator.
    g3 = next(r for r in rows if r.goal == "3")
    assert g3.ratio is None and g3.met is True and g3.theirs == why_c
    text = format_goals(rows) + "\n" + format_details(m)
    assert "skipped" in text and "pip install" in text


def test_without_a_c_compiler_the_comparison_is_skipped(tmp_path):
    exe, why = compile_c_tracer(tmp_path, compiler="no-such-c-compiler-here")
    assert exe is None and "no C compiler" in why and "no-such-c-compiler-here" in why
    exe, why = compile_c_tracer(tmp_path, source=tmp_path / "missing.c")
    assert exe is None and ("not found" in why or "no C compiler" in why)


def test_without_mitsuba_the_bench_says_how_to_install_it(monkeypatch):
    from photonlab import bench_mitsuba

    monkeypatch.setitem(sys.modules, "mitsuba", None)
    assert bench_mitsuba.mitsuba_or_none() is None
    with pytest.raises(Exception, match=r'photonlab\[bench\]'):
        bench_mitsuba.render_mitsuba("box", 4, 4, 1)


def test_relative_rmse_takes_the_reference_noise_out():
    from photonlab.bench_mitsuba import relative_rmse

    ref = np.ones((4, 4, 3))
    assert relative_rmse(ref * 1.1, ref) == pytest.approx(0.1)
    assert relative_rmse(ref * 1.1, ref, np.full_like(ref, 0.0036)) == pytest.approx(0.08)
    with pytest.raises(ValueError, match="reference's size"):
        relative_rmse(np.ones((2, 2, 3)), ref)


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_the_c_tracer_compiles_and_reports_its_figures(tmp_path):
    exe, why = compile_c_tracer(tmp_path, source=C_SOURCE)
    assert why is None
    out = parse_key_values(subprocess.run([str(exe), "3000", "7", str(tmp_path / "p.bin")], capture_output=True,
                                          text=True, check=True).stdout)
    assert out["stored"] == 3000 and out["bounces"] >= 3000 and out["emitted"] < 3000
    assert (tmp_path / "p.bin").stat().st_size == 3000 * 36
    # Bounces per emitted photon on the Cornell box: about 1.86 (photonlab's tracer agrees).
    assert abs(out["bounces_per_photon"] - 1.86) < 6 * out["bounces_per_photon_se"]


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_goal_3_alone_is_still_compared_with_the_c_tracer(monkeypatch):
    # `photonlab bench goals --goals 3` once printed "the C tracer did not run": only goal 1's
    # measurement ran it. Our side is stubbed here; the C tracer runs for real (0.2 s).
    import photonlab.bench_goals as bench_goals

    monkeypatch.setattr(bench_goals, "measure_cornell", lambda repeats, progress: {"cornell_bounces_per_cpu_s": 1e6})
    m = bench_goals.measure_goals(goals=(3,), quick=True, progress=False)
    (row,) = goal_rows(m)
    assert row.goal == "3" and row.theirs.startswith("C ") and row.ratio is not None, row
    assert "trace_box_s" not in m, "goal 1's whole-process trace is not measured when not asked for"
    m.update(cornell_bounces_per_photon=1.86, cornell_stored_power=np.array([1.65, 1.53, 1.31]))
    assert "C tracer:" in format_details(m)


def test_goal_4_is_taken_apart_into_records_and_cost_per_record():
    from photonlab.bench_goals import render_cache_figures

    printed = ("timings (CPU seconds)\n  direct              1.20 s\n  indirect            61.50 s\n"
               "  total               70.00 s\n  irradiance cache: 38976 records\nwrote x.png\n")
    assert render_cache_figures(printed) == {"records": 38976, "indirect_s": 61.5}
    assert render_cache_figures("wrote x.png\n") == {}
    m = figures(render_box64_records=7278, render_box64_indirect_s=5.6, render_fractal64_records=38976,
                render_fractal64_indirect_s=61.5)
    line = [x for x in format_details(m).splitlines() if x.startswith("goal 4 taken apart")]
    assert line == ["goal 4 taken apart: irradiance-cache records fractal_box 38976 against box 7278 (x5.36); "
                    "the indirect term's time per record, summed over the workers, 1.58 ms against 0.77 ms (x2.05)"]
    # Without the cache's figures (an older photonlab's output), no line and no error.
    assert "taken apart" not in format_details(figures())
