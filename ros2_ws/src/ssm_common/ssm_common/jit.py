"""Compile the plant's scalar hot loops with numba (the same Python source, run as machine code).

The RK4 substep (:mod:`~ssm_vehicle_sim.core.body_step`) is a few hundred float operations
repeated 10 000 times per simulated second; interpreted, it was a third of the whole
headless loop (docs/BENCHMARK.md). :func:`compile_scalar` hands such a function to
``numba.njit``: the *same* source becomes machine code, so there is no second implementation
to keep in step. The compiled function keeps the interpreted one as ``.py_func``.

Why the results stay bit for bit those of the interpreter (checked by
tests/unit/vehicle_sim/test_body_step.py on random states, and by the headless loop against
the graph):

* numba does not reorder or fuse float operations unless ``fastmath`` is asked for (it is
  not): every ``a * b + c`` stays a rounded multiply and a rounded add, in source order;
* ``math.sin/cos/atan2/sqrt`` call the same C library functions as CPython's ``math``;
* int arithmetic (times in ns) is 64-bit, which holds 292 years of ns.

``cache=True`` keeps the machine code in ``__pycache__`` beside the source (or numba's
per-user cache directory when that is read-only), so only the first process after a change
compiles (about 1 s); later ones load it in a few ms.

``SSM_JIT=0`` in the environment, or numba not installed, leaves the functions interpreted:
same results, about 3x slower plant.
"""
from __future__ import annotations

import os
from typing import Any, Callable, TypeVar

F = TypeVar('F', bound=Callable[..., Any])


def enabled() -> bool:
    """Whether functions are compiled: numba importable and ``SSM_JIT`` not ``0``."""
    if os.environ.get('SSM_JIT', '1') == '0':
        return False
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def compile_scalar(fn: F) -> F:
    """``numba.njit(cache=True)(fn)`` when :func:`enabled`, else ``fn`` itself."""
    if not enabled():
        return fn
    import numba
    return numba.njit(cache=True, nogil=True)(fn)  # type: ignore[return-value]


def interpreted(fn: Callable[..., Any]) -> Callable[..., Any]:
    """The Python function behind a compiled one (``fn`` itself if it is not compiled)."""
    return getattr(fn, 'py_func', fn)
