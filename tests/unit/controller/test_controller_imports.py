"""The controller core depends on numpy, OpenCV and a few ROS-free modules of ssm_common only
(its parameter machinery and facts; the optional numba compilation of ``ssm_common.jit``; the
CDR wire format of the standard messages, the stamp pairing and the topic contract, which
``core.session`` reads and writes): nothing simulated, no rclpy."""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import ssm_controller.core as core

CORE = Path(core.__file__).resolve().parent
ALLOWED_TOP = {'numpy', 'cv2', 'ssm_controller', '__future__'}
ALLOWED_MODULES = {'ssm_common.params', 'ssm_common.facts', 'ssm_common.raw_cdr', 'ssm_common.jit',
                   'ssm_common.pairing', 'ssm_common.topics'}


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
    return names


def test_core_imports_only_numpy_opencv_and_the_params_machinery():
    files = sorted(CORE.glob('*.py'))
    assert {f.name for f in files} >= {'detect.py', 'law.py', 'params.py', 'errors.py'}
    for f in files:
        for name in _imports(f):
            top = name.split('.')[0]
            ok = (top in ALLOWED_TOP or name in ALLOWED_MODULES or top in sys.stdlib_module_names
                  or name == 'ssm_common')  # its names are checked one by one below
            assert ok, f'{f.name} imports {name}'
        tree = ast.parse(f.read_text())
        for node in ast.walk(tree):  # 'from ssm_common import x' names its modules
            if isinstance(node, ast.ImportFrom) and node.module == 'ssm_common':
                for a in node.names:
                    assert f'ssm_common.{a.name}' in ALLOWED_MODULES, f'{f.name} imports ssm_common.{a.name}'


def test_importing_the_law_loads_no_ros_and_no_simulator():
    code = ('import sys, ssm_controller.core.law, ssm_controller.core.session, ssm_bench.detect; '
            'bad = [m for m in sys.modules if m.split(".")[0] in '
            '("rclpy", "ssm_vehicle_sim", "ssm_camera")]; print(bad); sys.exit(1 if bad else 0)')
    res = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stdout + res.stderr
