"""Conventions a user and a packager expect: help for every option, "did you mean", the API
visible to dir()/help(), summarising reprs, tables as tables, dependencies that are exactly
what the code imports, a LICENSE, documented exit codes."""

import ast
import sys
import tomllib
from pathlib import Path

import pytest

from photonlab.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]


def run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    c = capsys.readouterr()
    return code, c.out, c.err


def test_every_option_of_every_command_has_help():
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    missing = [f"{name} {a.option_strings or a.dest}" for name, sub in commands.items() for a in sub._actions
               if not a.help and a.dest != "help"]
    assert not missing, missing


@pytest.mark.parametrize("argv,hint", [
    (["trace", "cornel"], "did you mean 'cornell'"),
    (["scene"], "did you mean 'scenes'"),
    (["trace", "box", "--gloabl", "10"], "did you mean --global"),
    (["render", "box", "--method", "pth"], "did you mean 'path'"),
    (["figures", "--only", "boxx"], "did you mean 'box'"),
    (["trace", "box", "--use", "roulete=x.py"], "did you mean 'roulette'"),
])
def test_did_you_mean(argv, hint, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.py").write_text("def russian_roulette(*a):\n    pass\n")
    code, _, err = run(argv, capsys)
    assert code == 2 and hint in err, err


def test_dir_and_help_show_the_api():
    import pydoc

    import photonlab

    for name in ("load_scene", "trace_photons", "Pipeline", "PhotonMaps", "show_photons", "save_photon_maps",
                 "PhotonlabError", "__version__"):
        assert name in dir(photonlab)
    text = pydoc.render_doc(photonlab, renderer=pydoc.plaintext)
    assert "trace_photons(scene, n_global" in text and "class Pipeline" in text


def test_import_stays_lazy():
    import subprocess

    code = "import sys, photonlab; dir(photonlab); print('photonlab.tracer' in sys.modules, 'numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_trace_command_does_not_import_scipy(tmp_path):
    # Issue 15, goal 1: `photonlab trace` is timed as a whole process, and importing
    # scipy.spatial (for the k-d tree, which writing a photon-map file does not need) cost a
    # third of a second of it.
    import subprocess

    out = tmp_path / "box.npz"
    code = ("import sys; from photonlab.cli import main; "
            f"main(['trace', 'box', '--global', '2000', '--caustic', '200', '--out', {str(out)!r}]); "
            "print('RESULT', 'scipy.spatial' in sys.modules)")
    text = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.exists()
    assert text.split("RESULT")[-1].split() == ["False"]


def test_photon_maps_repr_summarises():
    from photonlab import trace_photons

    maps = trace_photons("box", 2000, 200, rng=0)
    text = repr(maps)
    assert len(text) < 400 and "2000 photons" in text and "200 photons" in text and "array" not in text


def test_scene_repr_summarises():
    from photonlab import load_scene

    text = repr(load_scene("box"))
    assert text.startswith("Scene('box': 12 triangles, 2 spheres") and "array" not in text and len(text) < 300


def test_tables_are_tables():
    from photonlab.bench import format_table

    text = format_table([{"n": 10, "t": 0.5}, {"n": 1000, "t": 12.25}], [("n", "triangles", "d"), ("t", "s", ".2f")])
    lines = text.splitlines()
    assert lines[0].split() == ["triangles", "s"] and set(lines[1]) <= {"-", " "}
    assert len({len(line) for line in lines}) == 1  # aligned columns


# Import names whose distribution is called differently.
DIST = {"PIL": "pillow", "skimage": "scikit-image", "OpenEXR": "openexr", "yaml": "pyyaml"}


def _imports(folder):
    found = set()
    for path in folder.rglob("*.py"):
        try:
            tree = ast.parse(path.read_text(encoding="utf-8"))
        except SyntaxError:  # tests/wrong/ holds deliberately broken student files
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                found.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split(".")[0])
    return {m for m in found if m not in sys.stdlib_module_names and m not in ("photonlab", "mpl_toolkits")}


def _declared(requirements):
    import re

    return {re.split(r"[<>=!~\[; ]", r, maxsplit=1)[0].lower().replace("_", "-") for r in requirements}


def test_dependencies_are_exactly_what_the_code_imports():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    imported = {DIST.get(m, m).lower().replace("_", "-") for m in _imports(ROOT / "photonlab")}
    # Student lessons and exercises import what they like; the package is photonlab/.
    # The dask extra is imported only where --scheduler is used (photonlab.cluster, bench), the
    # bench extra (Mitsuba) only by photonlab.bench_mitsuba.
    extras = _declared(project["optional-dependencies"]["dask"]) | _declared(project["optional-dependencies"]["bench"])
    assert imported - extras == _declared(project["dependencies"])
    tests = {DIST.get(m, m).lower().replace("_", "-") for m in _imports(ROOT / "tests")}
    tests -= {p.stem.lower().replace("_", "-") for p in (ROOT / "tests").rglob("*.py")}  # the tests' own helpers
    assert tests - _declared(project["dependencies"]) <= _declared(project["optional-dependencies"]["test"])


def test_license_and_version():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT" and (ROOT / "LICENSE").read_text().startswith("MIT License")
    import photonlab

    assert project["version"] == photonlab.__version__


def test_exit_codes_are_documented():
    readme = (ROOT / "README.md").read_text()
    assert "## Exit status" in readme
    for code in ("`0`", "`1`", "`2`", "`130`"):
        assert code in readme
