"""The packages depend on each other one way only (README, "Layout")."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUITE = {"bench_common", "csm", "synthetic", "baselines", "benchmarks", "reports"}

#: package -> the suite packages its modules may import.
ALLOWED = {
    "bench_common": set(),
    "csm": set(),
    "synthetic": {"bench_common"},
    "baselines": {"bench_common", "csm"},
    "benchmarks": {"bench_common", "csm", "synthetic", "baselines", "reports"},
    "reports": {"bench_common", "benchmarks"},
}


def imported_packages(package: str) -> dict[str, set[str]]:
    """Suite packages imported anywhere (lazy imports included) by each module."""
    found = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        names = set()
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                names |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
        found[str(path.relative_to(ROOT))] = (names & SUITE) - {package}
    return found


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_imports_only_packages_below(package):
    modules = imported_packages(package)
    assert modules, f"no modules found for {package}"
    wrong = {m: sorted(p - ALLOWED[package]) for m, p in modules.items() if p - ALLOWED[package]}
    assert not wrong, f"{package} imports packages it must not: {wrong}"


def test_reports_run_no_detector():
    # A report is rebuilt from results files alone: reports never imports a detector.
    for module, packages in imported_packages("reports").items():
        assert not packages & {"csm", "baselines", "synthetic"}, module
