"""Which canal a file or a session log belongs to: :func:`canal_digest`.

Two canals have the same digest exactly when their disks' centres and radii are bit-for-bit the
same (a canal saved and loaded again keeps its digest; a rebuilt, smoothed differently, placed or
refined canal gets a new one). A session log records the digest of the canal it ran
(:mod:`canalsa.control.trajectory_log`), so that ``canalsa refine`` can refuse a log of another
canal.
"""

from __future__ import annotations

import hashlib

import numpy as np

__all__ = ["canal_digest"]


def canal_digest(canal) -> str:
    """A short fingerprint of a canal's geometry: 16 hexadecimal digits.

    Parameters
    ----------
    canal : Canal
        Its ``centers`` (N, 3) and ``radii`` (N,), metres, are hashed (SHA-256, float64
        little-endian).

    Returns
    -------
    str
    """
    digest = hashlib.sha256()
    for array in (canal.centers, canal.radii):
        digest.update(np.ascontiguousarray(array, dtype="<f8").tobytes())
    return digest.hexdigest()[:16]
