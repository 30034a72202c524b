"""The generated pages of docs/ are what their generators write today, and the JSON schemas
accept what the loader accepts (every shipped file) and refuse what it refuses."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
import yaml

from hgtp_sumo.bench import Figure, report
from hgtp_sumo.config.schema import KINDS, json_schema
from hgtp_sumo.docgen import benchmarks, scenarios

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "scenarios").rglob("*.yaml"))


def test_docs_scenarios_is_current():
    committed = (ROOT / "docs" / "scenarios.md").read_text()
    assert committed == scenarios.render(), "docs/scenarios.md is stale: run `hgtp-sumo docs scenarios`"


def test_the_reference_lists_every_key_of_the_models():
    text = scenarios.render()
    for kind in KINDS:
        schema = json_schema(kind)
        for key in schema["properties"]:
            assert f"| `{key}` |" in text, f"{kind}.{key}"
        for name, node in schema.get("$defs", {}).items():
            assert f"### {name}\n" in text
            for key in node.get("properties", {}):
                assert f"| `{key}` |" in text, f"{name}.{key}"


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT / "scenarios")))
def test_every_shipped_file_is_valid_under_its_schema(path):
    kind = "sweep" if "sweeps" in path.parts else "scenario"
    errors = list(jsonschema.Draft202012Validator(json_schema(kind)).iter_errors(yaml.safe_load(path.read_text())))
    assert not errors, errors[0].message


def test_the_schema_refuses_what_the_loader_refuses():
    data = yaml.safe_load((ROOT / "scenarios" / "overtaking.yaml").read_text())
    validator = jsonschema.Draft202012Validator(json_schema("scenario"))
    for bad in ({"ego": {**data["ego"], "start": {**data["ego"]["start"], "speed_mps": -1.0}}},
                {"simulation": {**data["simulation"], "step_seconds": 0.1}},
                {"ego": {**data["ego"], "driver": {"type": "no_such_driver"}}}):
        assert list(validator.iter_errors({**data, **bad})), bad


def test_schema_command_writes_json(tmp_path):
    out = subprocess.run([sys.executable, "-m", "hgtp_sumo", "schema", "sweep", "--out", str(tmp_path / "s.json")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    schema = json.loads((tmp_path / "s.json").read_text())
    assert schema["$schema"].startswith("https://json-schema.org/") and "scenarios" in schema["properties"]


def test_benchmarks_page_from_bench_json_files(tmp_path, capsys):
    report([Figure("sim_step_overhead_us", 41.25, "us"), Figure("runs", 8, "")], str(tmp_path / "sim.json"))
    text = benchmarks.render(tmp_path)
    assert "## sim" in text and "| `sim_step_overhead_us` | 41.25 | us |" in text and "commit `" in text
    (tmp_path / "broken.json").write_text('{"x": 1}')
    with pytest.raises(benchmarks.BenchFileError, match="broken.json: x: expected"):
        benchmarks.render(tmp_path)


def test_docs_benchmarks_is_current_with_its_figures():
    page, figures = ROOT / "docs" / "benchmarks.md", ROOT / "docs" / "bench"
    assert page.read_text() == benchmarks.render(figures), \
        "docs/benchmarks.md is stale: run `hgtp-sumo docs benchmarks --from docs/bench`"
