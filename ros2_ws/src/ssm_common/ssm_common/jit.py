"""Hot scalar loops compiled by numba from their own Python source, where it pays.

The plant's 1 ms step (``ssm_vehicle_sim.core.step_kernel``), the renderer's pixel passes
(``ssm_camera.core.render_kernels``) and the detector's stripe pass
(``ssm_controller.core.stripe_kernel``) are plain Python functions of scalars and arrays.
Their modules :func:`register` them; :func:`activate` hands each to ``numba.njit`` and puts
the compiled function in the module in its place, so the *same* source runs as machine code
and there is no second implementation to keep in step. The Python function stays
available as the compiled one's ``.py_func`` (:func:`interpreted`).

**Where it is on.** Compiling costs a process about 0.8 CPU s at start-up (importing numba
and LLVM, loading the cached machine code) and 110 MiB; it saves about 0.15 CPU s per sim s
of plant, renderer and detector together (docs/BENCHMARK.md). So it is on by default where a
process runs many sim seconds of those loops back to back: the headless loop and the sweep
points (``HeadlessLoop`` calls ``activate(default=True)``), and the benchmark's component
figures. The ROS nodes call ``activate(default=False)``: a graph run of a few laps would pay
more at start-up than it saves, and the graph is bound by its messaging anyway.
``SSM_JIT=1`` in the environment turns it on everywhere (long graph runs, a robot's
controller), ``SSM_JIT=0`` off everywhere; without numba everything runs interpreted. The
numbers are the same in every case.

**Why the results are bit for bit those of the interpreter** (tests/unit/vehicle_sim/
test_body_step.py, test_step_kernel.py, tests/unit/camera/test_render_kernels.py,
tests/unit/controller/test_stripe_kernel.py; the headless loop against the graph):

* numba does not reorder or fuse float operations unless ``fastmath`` is asked for (it is
  not): every ``a * b + c`` stays a rounded multiply and a rounded add, in source order;
* ``math.sin/cos/atan2/sqrt`` call the same C library functions as CPython's ``math``;
* int arithmetic (times in ns) is 64-bit, which holds 292 years of ns.

``cache=True`` keeps the machine code in ``__pycache__`` beside the source (or numba's
per-user cache directory when that is read-only), so only the first process after a change
compiles (about 3 s for all of them); later ones load it in about 0.2 s.
"""
from __future__ import annotations

import os
import sys
from typing import Any, Callable

_registry: list[tuple[str, str, Callable[..., Any]]] = []
_active = False


def _wanted(default: bool) -> bool:
    env = os.environ.get('SSM_JIT', '')
    return env == '1' if env in ('0', '1') else default


def _numba_available() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def _compile(module: str, name: str, fn: Callable[..., Any]) -> None:
    import numba
    setattr(sys.modules[module], name, numba.njit(cache=True, nogil=True)(fn))


def register(module: str, **functions: Callable[..., Any]) -> None:
    """Compile ``functions`` into ``module`` (by the names given) when :func:`activate`
    turns compiling on (at once if it already is). Register a callee before its callers:
    a compiled caller finds its callees among the module's names when it is compiled."""
    for name, fn in functions.items():
        _registry.append((module, name, fn))
        if _active:
            _compile(module, name, fn)


def activate(default: bool = True) -> bool:
    """Turn compiling on for this process if ``SSM_JIT`` says so (``1``), or it is unset and
    ``default`` is True, and numba is installed; return whether it is on. Once on it stays
    on (a later ``activate(default=False)`` changes nothing)."""
    global _active
    if _active or not _wanted(default) or not _numba_available():
        return _active
    for module, name, fn in _registry:
        _compile(module, name, fn)
    _active = True
    return True


def active() -> bool:
    """Whether the registered functions are compiled in this process."""
    return _active


def interpreted(fn: Callable[..., Any]) -> Callable[..., Any]:
    """The Python function behind a compiled one (``fn`` itself if it is not compiled)."""
    return getattr(fn, 'py_func', fn)
