"""The build writes a manifest of the package's files (checked by the grader before it grades).

Everything else is in pyproject.toml.
"""

import importlib.util
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class build_py_with_manifest(build_py):
    """build_py, then photonlab/_manifest.json: the SHA-256 of every built file."""

    def run(self):
        super().run()
        if self.editable_mode:
            return      # an editable install changes as you edit: nothing to fix in stone
        here = Path(__file__).resolve().parent / "photonlab" / "grading" / "manifest.py"
        spec = importlib.util.spec_from_file_location("_photonlab_manifest", here)
        manifest = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(manifest)
        manifest.write_manifest(Path(self.build_lib) / "photonlab")


setup(cmdclass={"build_py": build_py_with_manifest})
