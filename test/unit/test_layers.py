"""Layer rules across the package (docs/architecture.md, Layers): study code stays out of the
runtime. No module under flexarm_nodes/ imports flexarm_studies, except the CLI; the studies
themselves are ROS-free (no rclpy, no node module)."""
from __future__ import annotations

import ast
from pathlib import Path

import flexarm_nodes
import flexarm_studies

ROOT = Path(flexarm_nodes.__file__).resolve().parent
ALLOWED = ROOT / 'cli'
STUDIES = Path(flexarm_studies.__file__).resolve().parent


def imported_modules(path: Path) -> set[str]:
    """Every module named by an import statement in the file (also inside functions)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module)
    return names


def imports(path: Path, package: str) -> bool:
    return any(m == package or m.startswith(package + '.') for m in imported_modules(path))


def test_runtime_modules_do_not_import_the_studies():
    importers = [str(path.relative_to(ROOT.parent)) for path in sorted(ROOT.rglob('*.py'))
                 if ALLOWED not in path.parents and imports(path, 'flexarm_studies')]
    assert importers == []


def test_the_studies_are_ros_free():
    offenders = [path.name for path in sorted(STUDIES.rglob('*.py'))
                 if imports(path, 'rclpy') or imports(path, 'flexarm_nodes.nodes')]
    assert offenders == []


def test_the_check_sees_imports_inside_functions(tmp_path):
    module = tmp_path / 'mod.py'
    module.write_text('def f():\n    from flexarm_studies import paper_runs\n')
    assert imported_modules(module) == {'flexarm_studies'}
