"""The rendering pass swaps like the tracing pass: one registry, one pipeline, the same checks."""

import json

import numpy as np
import pytest

from photonlab.errors import StageError
from photonlab.pipeline import Pipeline
from photonlab.render.renderer import render, settings_for
from photonlab.stages.gather import final_gather as reference_gather
from photonlab.stages.irradiance_cache import interpolate_irradiance, ward_weight
from photonlab.stages.registry import STAGES

SMALL = dict(width=16, height=16, n_global=4000, n_caustic=1000, workers=1, spp=1)


def test_every_stage_of_both_passes_has_one_record():
    rendering = {n for n, r in STAGES.items() if r.pass_ == "rendering"}
    assert {"radiance_estimate", "direct_irradiance", "final_gather", "ward_weight", "interpolate_irradiance",
            "ambient_occlusion"} <= rendering
    for record in STAGES.values():
        fn = record.load()
        assert fn.__name__ == record.function and fn.__doc__
        assert record.lesson or record.pass_ == "tracing"


def test_stages_command_prints_the_registry(capsys):
    from photonlab.cli import main

    assert main(["stages", "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in records] == list(STAGES)
    for r in records:
        assert {"name", "pass", "lesson", "reference"} <= set(r)
        module, function = r["reference"].split(":")
        assert function == STAGES[r["name"]].function and module.startswith("photonlab.")
    assert main(["stages"]) == 0
    table = capsys.readouterr().out
    assert "final_gather" in table and "rendering" in table and "07_four_terms" in table


def test_a_replaced_final_gather_is_what_the_renderer_calls():
    # Twice the reference's estimate, from the same random numbers: the indirect term doubles
    # exactly (gradients off, since a replaced gather gets none).
    def twice(point, normal, incoming, n_rays, rng):
        return 2 * reference_gather(point, normal, incoming, n_rays, rng)

    s = settings_for("draft", terms=("indirect",), cache_gradients=False, **SMALL)
    ref = render("cornell", s)
    mine = render("cornell", s, maps=ref.maps, pipeline=Pipeline(final_gather=twice))
    assert ref.terms["indirect"].max() > 0
    np.testing.assert_allclose(mine.terms["indirect"], 2 * ref.terms["indirect"], rtol=1e-6, atol=1e-12)


def test_a_replaced_stage_gets_the_pipeline_checks():
    def flat(point, normal, corner, edge_u, edge_v, radiance, visible, n_samples, rng):
        return np.zeros((len(point), 2))

    with pytest.raises(StageError, match="stage 'direct_irradiance' returned irradiance of shape"):
        render("cornell", settings_for("draft", terms=("direct",), **SMALL), pipeline=Pipeline(direct_irradiance=flat))

    def nan_ao(point, normal, hit_distance, n_rays, max_distance, rng):
        return np.full(len(point), np.nan)

    with pytest.raises(StageError, match="ambient_occlusion.*NaN"):
        render("cornell", settings_for("draft", method="ao", **SMALL), pipeline=Pipeline(ambient_occlusion=nan_ao))


def test_a_replaced_ward_weight_reaches_the_reference_interpolation():
    rng = np.random.default_rng(0)
    m, k = 50, 6
    point = rng.random((m, 3))
    normal = np.tile([0.0, 0.0, 1.0], (m, 1))
    pos = point[:, None, :] + 0.01 * rng.normal(size=(m, k, 3))
    nrm = np.broadcast_to(normal[:, None, :], (m, k, 3)).copy()
    irr, radius = rng.random((m, k, 3)), np.full((m, k), 0.5)
    args = (point, normal, pos, nrm, irr, radius, 0.3)
    ref_e, ref_c = interpolate_irradiance(*args)
    assert ref_c.all()
    p = Pipeline(ward_weight=lambda *a: np.zeros((len(a[0]), a[2].shape[1])))
    e, covered = p.interpolate_irradiance(*args)
    assert not covered.any() and not e.any()
    # The reference itself is untouched: no global state changed.
    np.testing.assert_array_equal(interpolate_irradiance(*args)[0], ref_e)
    assert Pipeline().interpolate_irradiance is interpolate_irradiance
    assert np.allclose(Pipeline(ward_weight=ward_weight).interpolate_irradiance(*args)[0], ref_e)


def test_a_replacement_no_method_calls_is_named(recwarn):
    def dark(point, normal, hit_distance, n_rays, max_distance, rng):
        return np.zeros(len(point))

    with pytest.warns(UserWarning, match="does not call ambient_occlusion"):
        render("cornell", settings_for("draft", method="path", **SMALL), pipeline=Pipeline(ambient_occlusion=dark))


def test_graded_only_stages_cannot_be_swapped_in():
    with pytest.raises(StageError, match="no pass calls it"):
        Pipeline(locate_photons=lambda tree, points, k, max_radius: None)


def test_render_command_takes_use(tmp_path, capsys):
    from photonlab.cli import main

    mine = tmp_path / "my_ao.py"
    mine.write_text("import numpy as np\n"
                    "def ambient_occlusion(point, normal, hit_distance, n_rays, max_distance, rng):\n"
                    "    return np.full(len(point), 0.5)\n")
    out = tmp_path / "ao.png"
    assert main(["render", "cornell", "--method", "ao", "--width", "8", "--height", "8", "--spp", "1", "--quiet",
                 "--use", f"ambient_occlusion={mine}", "--out", str(out), "--hdr", str(tmp_path / "ao.npy")]) == 0
    assert "using your ambient_occlusion" in capsys.readouterr().out
    hdr = np.load(tmp_path / "ao.npy")
    seen = hdr[..., 0] > 0
    assert seen.any() and np.allclose(hdr[seen], 0.5, atol=1e-6)
    bad = tmp_path / "bad.py"
    bad.write_text("def ambient_occlusion(point, normal):\n    return 0\n")
    assert main(["render", "cornell", "--method", "ao", "--width", "8", "--height", "8", "--quiet",
                 "--use", f"ambient_occlusion={bad}", "--out", str(tmp_path / "b.png")]) == 2
    assert "give it that signature" in capsys.readouterr().err
