"""The damped-least-squares IK step, compiled (numba): one call per controller tick.

:class:`canalsa.robots.sim.ik.DifferentialIK` asks MuJoCo for the end-effector Jacobian and
orientation, then :func:`dls_step` does the rest in one compiled call: the pose error, the
weighted normal equations, their Cholesky solve, the velocity scaling, the joint-limit clipping
and the integration ``q += dq``. The same arithmetic in NumPy took about 20 small array calls
(40-50 us per tick in Python overhead, for a 7 x 7 system); compiled it takes a few
microseconds.

Status codes returned by :func:`dls_step`: :data:`STEP_OK`, :data:`NOT_POSITIVE_DEFINITE`,
:data:`NOT_FINITE` (the configuration is then left unchanged).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["STEP_OK", "NOT_POSITIVE_DEFINITE", "NOT_FINITE", "dls_step", "largest_gap"]

#: The step was taken.
STEP_OK = 0
#: The normal equations were not positive definite (cannot happen with a positive regulariser).
NOT_POSITIVE_DEFINITE = 1
#: The step was not finite (a non-finite target or Jacobian).
NOT_FINITE = 2


@numba.njit(cache=True)
def largest_gap(qpos: np.ndarray, arm_qpos: np.ndarray, measured: np.ndarray) -> float:
    """``max |qpos[arm_qpos] - measured|``, radians (NaN counts as an infinite gap)."""
    gap = 0.0
    for k in range(arm_qpos.shape[0]):
        difference = abs(qpos[arm_qpos[k]] - measured[k])
        if not difference <= gap:  # also true for NaN
            gap = difference if math.isfinite(difference) else math.inf
    return gap


@numba.njit(cache=True)
def _rotation_error(target_wxyz: np.ndarray, current_wxyz: np.ndarray, out: np.ndarray) -> None:
    """Rotation vector (rad, world frame) from ``current`` to ``target``: ``target * current^-1``.

    As ``mju_mulQuat(target, mju_negQuat(current))`` then ``mju_quat2Vel(., 1)``: the angle is
    wrapped into [-pi, pi].
    """
    aw, ax, ay, az = target_wxyz[0], target_wxyz[1], target_wxyz[2], target_wxyz[3]
    bw, bx, by, bz = current_wxyz[0], -current_wxyz[1], -current_wxyz[2], -current_wxyz[3]
    w = aw * bw - ax * bx - ay * by - az * bz
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    sine = math.sqrt(x * x + y * y + z * z)
    if sine < 1e-15:
        out[0] = out[1] = out[2] = 0.0
        return
    angle = 2.0 * math.atan2(sine, w)
    if angle > math.pi:
        angle -= 2.0 * math.pi
    scale = angle / sine
    out[0], out[1], out[2] = x * scale, y * scale, z * scale


@numba.njit(cache=True)
def dls_step(
    qpos: np.ndarray,
    arm_qpos: np.ndarray,
    arm_dofs: np.ndarray,
    jac_position: np.ndarray,
    jac_rotation: np.ndarray,
    site_position: np.ndarray,
    site_wxyz: np.ndarray,
    target_position: np.ndarray,
    target_wxyz: np.ndarray,
    weights: np.ndarray,
    posture_cost: float,
    damping: float,
    home_arm: np.ndarray,
    step_limits: np.ndarray,
    low_gain: np.ndarray,
    high_gain: np.ndarray,
    limit_gain: float,
    step: np.ndarray,
) -> int:
    """One damped-least-squares step of the arm joints, integrated into ``qpos`` in place.

    Minimises ``|W (J dq - e)|^2 + p^2 |dq - (q_home - q)|^2 + (damping + |W e|^2) |dq|^2``
    (``W = diag(weights)``, ``e`` the pose error: position, then rotation vector), scales ``dq``
    down uniformly until every ``|dq_k| <= step_limits[k]``, clips it to ``limit_gain`` of the
    distance to each joint limit (``low_gain = limit_gain * lower``, ``high_gain`` likewise), and
    adds it to ``qpos[arm_qpos]``.

    Parameters
    ----------
    qpos : ndarray, shape (nq,)
        The IK configuration; its arm entries are updated (unless the status is not OK).
    arm_qpos, arm_dofs : ndarray of int, shape (n,)
        The arm joints' addresses in ``qpos`` and in the Jacobian's columns.
    jac_position, jac_rotation : ndarray, shape (3, nv)
        The end-effector site's Jacobian at ``qpos`` (``mujoco.mj_jacSite``).
    site_position : ndarray, shape (3,)
        The site's position, metres.
    site_wxyz : ndarray, shape (4,)
        The site's orientation, scalar-first unit quaternion.
    target_position : ndarray, shape (3,)
    target_wxyz : ndarray, shape (4,)
        The commanded pose, metres and scalar-first unit quaternion.
    weights : ndarray, shape (6,)
        Position cost (x3, per metre) then orientation cost (x3, per radian).
    posture_cost, damping : float
        Posture weight (per radian) and Levenberg-Marquardt damping.
    home_arm : ndarray, shape (n,)
        The arm's home posture, radians.
    step_limits : ndarray, shape (n,)
        The largest step of each joint (velocity limit x period), radians.
    low_gain, high_gain : ndarray, shape (n,)
        ``limit_gain`` times each joint's lower and upper limit, radians.
    limit_gain : float
        Fraction of the distance to a joint limit one step may cover.
    step : ndarray, shape (n,)
        Output: the step taken, radians.

    Returns
    -------
    int
        :data:`STEP_OK`, :data:`NOT_POSITIVE_DEFINITE` or :data:`NOT_FINITE`.
    """
    n = arm_qpos.shape[0]
    error = np.empty(6)
    for i in range(3):
        error[i] = (target_position[i] - site_position[i]) * weights[i]
    rotation = np.empty(3)
    _rotation_error(target_wxyz, site_wxyz, rotation)
    for i in range(3):
        error[3 + i] = rotation[i] * weights[3 + i]
    jacobian = np.empty((6, n))
    for k in range(n):
        column = arm_dofs[k]
        for i in range(3):
            jacobian[i, k] = jac_position[i, column] * weights[i]
            jacobian[3 + i, k] = jac_rotation[i, column] * weights[3 + i]
    squared_error = 0.0
    for i in range(6):
        squared_error += error[i] * error[i]
    posture = posture_cost * posture_cost
    regulariser = posture + damping + squared_error
    # normal equations H dq = g, H symmetric positive definite: Cholesky H = L L^T in place
    hessian = np.empty((n, n))
    gradient = np.empty(n)
    for a in range(n):
        total = 0.0
        for i in range(6):
            total += jacobian[i, a] * error[i]
        gradient[a] = total + posture * (home_arm[a] - qpos[arm_qpos[a]])
        for b in range(a + 1):
            total = 0.0
            for i in range(6):
                total += jacobian[i, a] * jacobian[i, b]
            hessian[a, b] = total
        hessian[a, a] += regulariser
    for a in range(n):
        for b in range(a + 1):
            total = hessian[a, b]
            for c in range(b):
                total -= hessian[a, c] * hessian[b, c]
            if a == b:
                if not math.isfinite(total):
                    return NOT_FINITE  # a non-finite target, configuration or Jacobian
                if total <= 0.0:
                    return NOT_POSITIVE_DEFINITE
                hessian[a, a] = math.sqrt(total)
            else:
                hessian[a, b] = total / hessian[b, b]
    for a in range(n):  # forward: L y = g
        total = gradient[a]
        for c in range(a):
            total -= hessian[a, c] * step[c]
        step[a] = total / hessian[a, a]
    for a in range(n - 1, -1, -1):  # backward: L^T dq = y
        total = step[a]
        for c in range(a + 1, n):
            total -= hessian[c, a] * step[c]
        step[a] = total / hessian[a, a]
    ratio = 0.0
    for a in range(n):
        if not math.isfinite(step[a]):
            return NOT_FINITE
        ratio = max(ratio, abs(step[a]) / step_limits[a])
    for a in range(n):
        if ratio > 1.0:
            step[a] /= ratio
        current = qpos[arm_qpos[a]]
        step[a] = max(min(step[a], high_gain[a] - limit_gain * current), low_gain[a] - limit_gain * current)
        qpos[arm_qpos[a]] = current + step[a]
    return STEP_OK
