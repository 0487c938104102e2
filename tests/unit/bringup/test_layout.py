"""The house rules of docs/ARCHITECTURE.md's package table, checked on every file.

Each package imports only the packages its row allows, no two files (or packages) import
each other in a circle, no package holds more than a quarter of the Python lines, and every
package.xml names the ssm packages its code imports.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[3] / 'ros2_ws' / 'src'

#: package -> the ssm packages it may import (a 'pkg.sub' entry allows only that subpackage)
ALLOWED: dict[str, set[str]] = {
    'ssm_common': set(),
    'ssm_vehicle_sim': {'ssm_common'},
    'ssm_camera': {'ssm_common', 'ssm_vehicle_sim.core'},
    'ssm_controller': {'ssm_common'},
    'ssm_mocap': {'ssm_common'},
    'ssm_bag': {'ssm_common'},
    'ssm_recorder': {'ssm_common', 'ssm_bag'},
    'ssm_analysis': {'ssm_common', 'ssm_bag', 'ssm_vehicle_sim.core'},
    'ssm_view': {'ssm_common', 'ssm_bag'},
    'ssm_bringup': {'ssm_common', 'ssm_vehicle_sim', 'ssm_camera', 'ssm_controller', 'ssm_mocap',
                    'ssm_bag', 'ssm_recorder', 'ssm_analysis', 'ssm_view'},
    'ssm_tools': {'ssm_common'},
    'ssm_playback': {'ssm_common', 'ssm_bag', 'ssm_controller'},
    'ssm_sweep': {'ssm_common', 'ssm_vehicle_sim', 'ssm_bag', 'ssm_analysis', 'ssm_bringup'},
    'ssm_bench': None,  # type: ignore[dict-item]  # benchmarks may import anything
}
NODE_PACKAGES = ('ssm_vehicle_sim', 'ssm_camera', 'ssm_controller', 'ssm_mocap', 'ssm_recorder')


def _modules() -> dict[str, Path]:
    """Every module of every package: dotted name -> file."""
    out = {}
    for pkg in ALLOWED:
        for f in sorted((SRC / pkg / pkg).rglob('*.py')):
            parts = list(f.relative_to(SRC / pkg).with_suffix('').parts)
            if parts[-1] == '__init__':
                parts.pop()
            out['.'.join(parts)] = f
    for f in sorted((SRC / 'ssm_bringup' / 'launch').glob('*.py')):
        out[f'ssm_bringup.launch.{f.stem.replace(".", "_")}'] = f
    return out


MODULES = _modules()


def _imports(path: Path) -> set[str]:
    """The ssm modules a file imports, at any depth of its code (lazy imports count too), and
    the ones it runs as a process (``'-m', 'ssm_x.mod'``)."""
    text = path.read_text()
    found = set(re.findall(r"'-m',\s*'(ssm_[\w.]+)'", text))
    for node in ast.walk(ast.parse(text, str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f'{node.module}.{a.name}' for a in node.names]
        else:
            continue
        for name in names:
            if name.startswith('ssm_'):
                # the longest prefix that is a module of ours ('pkg.mod.Class' -> 'pkg.mod')
                while name not in MODULES and '.' in name:
                    name = name.rsplit('.', 1)[0]
                found.add(name)
    return found


GRAPH = {mod: _imports(path) - {mod} for mod, path in MODULES.items()}


def test_the_layout_has_every_package_of_the_table():
    assert sorted(p.name for p in SRC.iterdir() if (p / 'package.xml').exists()) == sorted(ALLOWED)


@pytest.mark.parametrize('pkg', sorted(ALLOWED))
def test_imports_point_down_the_package_table(pkg):
    allowed = ALLOWED[pkg]
    if allowed is None:
        return
    bad = []
    for mod, deps in GRAPH.items():
        if mod.split('.')[0] != pkg:
            continue
        for dep in deps:
            top = dep.split('.')[0]
            if top == pkg or top in allowed or any(dep == a or dep.startswith(a + '.')
                                                   for a in allowed):
                continue
            bad.append(f'{mod} imports {dep}')
    assert not bad, f'{pkg} may import only {sorted(allowed)}: ' + '; '.join(sorted(bad))


def test_no_circle_of_imports_between_files():
    state: dict[str, int] = {}
    circles = []

    def visit(mod: str, stack: list[str]) -> None:
        state[mod] = 1
        for dep in sorted(GRAPH.get(mod, ())):
            if dep not in GRAPH:
                continue
            if state.get(dep) == 1:
                circles.append(' -> '.join(stack[stack.index(dep):] + [dep]))
            elif dep not in state:
                visit(dep, stack + [dep])
        state[mod] = 2

    for mod in sorted(GRAPH):
        if mod not in state:
            visit(mod, [mod])
    assert not circles, circles


def test_no_circle_of_imports_between_packages():
    deps = {pkg: set() for pkg in ALLOWED}
    for mod, mods in GRAPH.items():
        for dep in mods:
            if dep.split('.')[0] != mod.split('.')[0]:
                deps[mod.split('.')[0]].add(dep.split('.')[0])
    for a, targets in deps.items():
        for b in targets:
            assert a not in deps.get(b, set()), f'{a} and {b} import each other'


def test_no_package_holds_more_than_a_quarter_of_the_lines():
    lines = {pkg: sum(len(f.read_text().splitlines()) for f in (SRC / pkg).rglob('*.py'))
             for pkg in ALLOWED}
    total = sum(lines.values())
    fat = {pkg: f'{n / total:.0%}' for pkg, n in lines.items() if n > total / 4}
    assert not fat, f'packages over 25 % of {total} lines: {fat}'


@pytest.mark.parametrize('pkg', sorted(ALLOWED))
def test_package_xml_names_the_ssm_packages_the_code_imports(pkg):
    xml = (SRC / pkg / 'package.xml').read_text()
    declared = set(re.findall(r'<(?:exec_)?depend>(ssm_\w+)</(?:exec_)?depend>', xml))
    used = {dep.split('.')[0] for mod, deps in GRAPH.items() if mod.split('.')[0] == pkg
            for dep in deps} - {pkg}
    assert used <= declared, f'{pkg}/package.xml lacks {sorted(used - declared)}'
    assert declared <= used, f'{pkg}/package.xml declares unused {sorted(declared - used)}'


@pytest.mark.parametrize('pkg', NODE_PACKAGES)
def test_node_packages_keep_a_ros_free_core_and_a_node_module(pkg):
    assert (SRC / pkg / pkg / 'node.py').exists()
    for f in (SRC / pkg / pkg / 'core').rglob('*.py'):
        tree = ast.parse(f.read_text())
        roots = {a.name.split('.')[0] for n in ast.walk(tree) if isinstance(n, ast.Import)
                 for a in n.names}
        roots |= {n.module.split('.')[0] for n in ast.walk(tree)
                  if isinstance(n, ast.ImportFrom) and n.module and n.level == 0}
        assert 'rclpy' not in roots, f'{f} imports rclpy'
    setup = (SRC / pkg / 'setup.py').read_text()
    assert re.search(rf"'\w+ = {pkg}\.node:main'", setup), f'{pkg} has no node executable'
