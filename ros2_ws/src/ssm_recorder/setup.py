"""Build description of the ament_python package ssm_recorder.

The recorder's hot path is a C extension, ``ssm_recorder._native``
(``ssm_recorder/native/*.c``), built against rcl: its headers and libraries come from the
prefix that holds ``include/rcl/rcl/rcl.h``, i.e. the rclpy wheels' ``sys.prefix`` or an apt
install's ``/opt/ros/jazzy`` (``AMENT_PREFIX_PATH``). The extension is optional: where no C
compiler or no rcl headers are found the build says so and the recorder runs its Python
core (``recorder.native: false`` behaviour, see ``ssm_recorder.core.native``).
"""
import importlib.util
import os
import sys
from pathlib import Path
from glob import glob

from setuptools import Extension, find_packages, setup
from setuptools.command.build_ext import build_ext

PACKAGE = 'ssm_recorder'


def _rcl_prefix() -> str | None:
    """The install prefix whose include/ holds rcl's headers, or None: rclpy's own prefix
    first (colcon's build overrides ``sys.prefix`` with the package's install prefix)."""
    prefixes = []
    spec = importlib.util.find_spec('rclpy')
    if spec is not None and spec.origin:  # PREFIX/lib/pythonX.Y/site-packages/rclpy/__init__.py
        prefixes.append(str(Path(spec.origin).resolve().parents[4]))
    prefixes += [sys.prefix] + [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(
        os.pathsep) if p]
    for prefix in prefixes:
        if os.path.isfile(os.path.join(prefix, 'include', 'rcl', 'rcl', 'rcl.h')):
            return prefix
    return None


def _native_extensions() -> list[Extension]:
    prefix = _rcl_prefix()
    if prefix is None:
        print('ssm_recorder: no rcl headers (include/rcl/rcl/rcl.h) in sys.prefix or '
              'AMENT_PREFIX_PATH; building without the native recorder', file=sys.stderr)
        return []
    lib = os.path.join(prefix, 'lib')
    return [Extension(
        f'{PACKAGE}._native',
        sources=sorted(glob(f'{PACKAGE}/native/*.c')),
        depends=sorted(glob(f'{PACKAGE}/native/*.h')),
        include_dirs=sorted(glob(os.path.join(prefix, 'include', '*', ''))),
        library_dirs=[lib], runtime_library_dirs=[lib],
        libraries=['rcl', 'rmw', 'rcutils'],
        extra_compile_args=['-O2', '-std=gnu11', '-Wall', '-Wno-missing-braces'])]


class OptionalBuildExt(build_ext):
    """Build the native recorder if this machine can; say why not otherwise."""

    def build_extensions(self):
        built = []
        for ext in self.extensions:
            try:
                self.build_extension(ext)
                built.append(ext)
            except Exception as exc:  # CompileError, LinkError, no compiler at all
                print(f'ssm_recorder: the native recorder was not built ({exc}); the '
                      'recorder runs its Python core', file=sys.stderr)
        self.extensions = built  # a develop install copies only what was built

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    ext_modules=_native_extensions(),
    cmdclass={'build_ext': OptionalBuildExt},
    zip_safe=False,
    maintainer='ssm-sim developers',
    maintainer_email='ssm-sim@example.org',
    description="Recorder of ssm-sim: subscribes to the graph's topics and writes them, byte for byte, to an MCAP rosbag2 bag; reports its progress for lockstep back-pressure.",
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = ssm_recorder.node:main'
        ],
    },
)
