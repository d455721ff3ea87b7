"""What the compiled loops share (``evaluate.kernels``, ``syntax.bulk``): numba's compiler, and
a function rebound to compiled helpers.

numba compiles a call to a global only when that global is itself compiled, yet the module's
functions stay plain Python (the reference, and importable without numba's 0.3 s): each loop is
compiled from a copy of its function that sees the compiled helpers under their names.
"""

from __future__ import annotations

from collections.abc import Callable
from types import FunctionType
from typing import Any

__all__ = ["Compile", "compiler", "rebound"]

Compile = Callable[[Callable[..., Any]], Callable[..., Any]]


def compiler() -> Compile | None:
    """numba's ``njit`` as the loops use it (cached on disk, without the GIL), None without
    numba. Arithmetic as numpy's (``error_model="numpy"``): a division by zero is an infinity or
    a NaN, as on the numpy path, never Python's ``ZeroDivisionError``."""
    try:
        import numba
    except ImportError:
        return None

    def compile(function: Callable[..., Any]) -> Callable[..., Any]:
        loop: Callable[..., Any] = numba.njit(cache=True, nogil=True, error_model="numpy")(function)
        return loop

    return compile


def rebound(function: Callable[..., Any], **names: Any) -> Callable[..., Any]:
    """``function`` seeing ``names`` (compiled helpers) instead of the module's globals."""
    assert isinstance(function, FunctionType)
    scope = dict(function.__globals__, **names)
    copy = FunctionType(function.__code__, scope, function.__name__, function.__defaults__)
    copy.__qualname__ = function.__qualname__
    copy.__doc__ = function.__doc__
    return copy
