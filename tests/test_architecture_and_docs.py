"""The architecture rules and the README stay true."""

import ast
import csv
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

FORBIDDEN = {
    "human_model": {"viser", "app"},
    "fatigue": {"viser", "app", "pinocchio", "human_model"},
    "app": set(),
}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module.split(".")[0])
    return out


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_packages_import_only_what_the_architecture_allows(package):
    for path in (ROOT / package).rglob("*.py"):
        used = _imports(path)
        if package == "app" and "web" not in path.relative_to(ROOT / "app").parts:
            assert "viser" not in used, f"{path}: viser outside app/web"
        bad = used & FORBIDDEN[package]
        assert not bad, f"{path} imports {bad}"


def test_readme_opens_with_the_two_commands_and_lists_every_dof_convention():
    text = (ROOT / "README.md").read_text()
    head = text[:400]
    assert "make run" in head and "make test" in head
    with (ROOT / "assets/data/skeleton_anatomy.csv").open() as fh:
        for row in csv.DictReader(fh):
            assert re.search(
                rf"`{row['dof']}` \| \{row['axis']} \| {re.escape(row['positive_direction'])} \|",
                text,
            ), row["dof"]


def test_ci_calls_the_readme_test_command():
    assert "make test" in (ROOT / ".ci/run").read_text()


def test_readme_python_example_runs():
    text = (ROOT / "README.md").read_text()
    code = text.split("## Using it from Python", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - our own documentation
    assert namespace["res"].converged
