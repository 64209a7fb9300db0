"""When the core uses its numba kernels: only where numba's import is already paid.

``import numba`` plus loading cached kernels costs a fresh process about half a second, more
than ``canalsa build`` of the bundled demonstrations does in all, so the build runs in numpy
and plain Python (:mod:`canalsa.core.align.wavefront`, :mod:`canalsa.core.smoothing.tangent_arrays`,
:mod:`canalsa.core.smoothing.banded_cholesky`). Each of those has a numba twin that gives the
same results faster per call; the twin runs where numba is imported already (the simulator
imports it), or where the work is large enough to repay the import (each module says when).
"""

from __future__ import annotations

import sys

__all__ = ["numba_imported"]


def numba_imported() -> bool:
    """Whether this process has imported numba already (its kernels then cost nothing extra)."""
    return "numba" in sys.modules
