"""The floating-point kernels of this process: what decides the last bits of the robot's geometry.

The same commit can decide otherwise on another CPU, because numpy dispatches its loops to the
SIMD targets the CPU has and OpenBLAS picks a core for it; the decisions follow the last bits.
A benchmark document and the behaviour fingerprint record them, so rows are compared only where
they can be equal. ``NPY_DISABLE_CPU_FEATURES`` (read once, when numpy is imported) turns targets off.
"""

from __future__ import annotations

import ctypes
import glob
import os
from typing import Any

import numpy as np

__all__ = ["float_kernels"]


def float_kernels() -> dict[str, Any]:
    """What decides the last bits of this machine's floating-point results: numpy's dispatched SIMD
    targets and the core OpenBLAS chose (``unknown`` when it cannot be asked)."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__  # type: ignore[import-not-found]

        simd = [name for name in __cpu_dispatch__ if __cpu_features__.get(name)]
    except ImportError:
        simd = ["unknown"]
    core = "unknown"
    for path in sorted(glob.glob(os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs", "*openblas*"))):
        try:
            corename = ctypes.CDLL(path).scipy_openblas_get_corename64_
        except (OSError, AttributeError):
            continue
        corename.restype = ctypes.c_char_p
        core = corename().decode()
        break
    return {"numpy_simd": simd, "openblas_core": core}
