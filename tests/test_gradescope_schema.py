"""results.json of 'photonlab grade' against Gradescope's output format, every key checked.

Gradescope's specification defines a ``max_score`` per test but none at the top level, so
the grader keeps the total in ``extra_data``.
"""

import json
from pathlib import Path

import jsonschema

from photonlab.cli import main

SCHEMA = json.loads((Path(__file__).parent / "data" / "gradescope_results.schema.json").read_text())


def test_the_schema_itself_is_valid_and_strict():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    v = jsonschema.Draft202012Validator(SCHEMA)
    assert v.is_valid({"score": 1.0, "tests": [{"name": "a", "score": 1.0, "max_score": 1.0, "status": "passed"}]})
    assert not v.is_valid({"score": 1.0, "max_score": 2.0})
    assert not v.is_valid({"tests": [{"name": "a", "status": "ok"}]})


def test_results_json_is_exactly_gradescopes_format(tmp_path):
    out = tmp_path / "results.json"
    main(["grade", "--reference", "--lessons", "setup", "--results", str(out)])
    results = json.loads(out.read_text())
    jsonschema.validate(results, SCHEMA)
    assert results["extra_data"]["max_score"] == sum(t["max_score"] for t in results["tests"])
