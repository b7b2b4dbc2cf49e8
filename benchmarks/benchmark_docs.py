"""The README's and docs/study.md's benchmark sections, generated (never typed) from the summary
the package ships (``src/tdcflc/data/benchmark/paper-ankle.json``).

    python benchmarks/benchmark_docs.py [--summary RUN/summary.json]

``--summary`` (a ``tdcflc benchmark-report`` folder's summary.json) is first copied over the
shipped file. Then README.md between ``<!-- BEGIN benchmark -->`` and ``<!-- END benchmark -->``
gets :func:`tdcflc.report.benchmark.readme_section` and docs/study.md between
``<!-- BEGIN benchmark-tables -->`` and ``<!-- END benchmark-tables -->`` the report's setting
sections; tests/test_readme.py checks that both are these renderings of the shipped file.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

SHIPPED = ROOT / "src" / "tdcflc" / "data" / "benchmark" / "paper-ankle.json"
TARGETS = {
    "benchmark": ROOT / "README.md",
    "benchmark-tables": ROOT / "docs" / "study.md",
}


def _markers(name: str) -> tuple[str, str]:
    return f"<!-- BEGIN {name} -->", f"<!-- END {name} -->"


def rendered(summary: dict) -> dict[str, str]:
    """Each target's section text."""
    from tdcflc.report.benchmark import markdown, readme_section

    md = markdown(summary)
    tables = md[md.index("## What survives") :].replace("## ", "### ")
    return {"benchmark": readme_section(summary), "benchmark-tables": tables.strip()}


def section(path: Path, name: str) -> str:
    text = path.read_text(encoding="utf-8")
    a, b = _markers(name)
    return text[text.index(a) + len(a) : text.index(b)].strip()


def write_section(path: Path, name: str, body: str) -> None:
    text = path.read_text(encoding="utf-8")
    a, b = _markers(name)
    i, j = text.index(a) + len(a), text.index(b)
    path.write_text(text[:i] + "\n" + body + "\n" + text[j:], encoding="utf-8")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--summary", type=Path, help="a benchmark-report folder's summary.json")
    args = ap.parse_args()
    if args.summary:
        SHIPPED.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(args.summary, SHIPPED)
    summary = json.loads(SHIPPED.read_text(encoding="utf-8"))
    for name, body in rendered(summary).items():
        write_section(TARGETS[name], name, body)
        print(f"wrote {TARGETS[name].relative_to(ROOT)} section {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
