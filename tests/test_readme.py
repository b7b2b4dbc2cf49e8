"""The README's Python examples run as written (in a temporary folder)."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_has_python_examples():
    assert BLOCKS, "README.md has no ```python block"


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_readme_example_runs(code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, str(README), "exec"), {"__name__": "__readme__"})
    assert capsys.readouterr().out.strip(), "the example printed nothing"


def test_readme_robot_table_is_the_generated_one():
    """The README's table of the shipped robots' default runs is benchmarks/robots_reproduce.py's
    rendering of its data file (generated from the runs, never typed)."""
    import importlib.util
    import json

    root = README.parent
    spec = importlib.util.spec_from_file_location("rr", root / "benchmarks" / "robots_reproduce.py")
    rr = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(rr)
    rows = json.loads((root / "benchmarks" / "robots_reproduce.json").read_text())
    assert {r["robot"] for r in rows} == {"darwin", "op3"}
    assert rr.readme_table(README) == rr.render(rows).strip()


def test_readme_and_study_benchmark_sections_are_the_shipped_summarys():
    """The README's benchmark section and docs/study.md's benchmark tables are
    benchmarks/benchmark_docs.py's rendering of the shipped summary (never typed)."""
    import importlib.util
    import json

    root = README.parent
    spec = importlib.util.spec_from_file_location("bd", root / "benchmarks" / "benchmark_docs.py")
    bd = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bd)
    summary = json.loads(bd.SHIPPED.read_text(encoding="utf-8"))
    for name, body in bd.rendered(summary).items():
        assert bd.section(bd.TARGETS[name], name) == body.strip(), name
