"""Rotation maths of the room capture's registration (camlight.room.registration): so(3)'s
exponential and logarithm, the angle between rotations, the weighted Kabsch fit of one ray set
to another, and RANSAC over minimal two-ray rotations.

Shapes: rays (..., 3) unit vectors; rotations (3, 3) float64.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ..errors import UsageError

__all__ = ["angle_between_rad", "interpolate_rotation", "kabsch_rotation", "ransac_rotation",
           "rotation_exp", "rotation_log"]

def rotation_log(r: np.ndarray) -> np.ndarray:
    """The axis-angle vector (3,) (radians) of a rotation matrix (3, 3).

    Parameters
    ----------
    r : (3, 3) rotation matrix.

    Returns
    -------
    (3,) float64 : the unit axis times the angle in radians, in [0, pi] (OpenCV's Rodrigues).
    """
    vec, _ = cv2.Rodrigues(np.asarray(r, np.float64))
    return vec.ravel()


def rotation_exp(w: np.ndarray) -> np.ndarray:
    """The rotation matrix (3, 3) of an axis-angle vector (3,) (radians).

    Parameters
    ----------
    w : (3,) axis times angle, radians (right-handed: counter-clockwise about the axis seen
        from its tip).

    Returns
    -------
    (3, 3) float64 rotation; `rotation_log` inverts it for angles below pi.

    Examples
    --------
    A quarter turn about +y takes +z to +x (a positive yaw, docs/conventions.md):

    >>> r = rotation_exp([0.0, np.pi / 2, 0.0])
    >>> (r @ [0.0, 0.0, 1.0]).round(6).tolist(), round(angle_between_rad(np.eye(3), r), 6)
    ([1.0, 0.0, 0.0], 1.570796)
    """
    mat, _ = cv2.Rodrigues(np.asarray(w, np.float64).reshape(3, 1))
    return mat


def interpolate_rotation(rotations: list, times: list, t: float, base: int = 0) -> np.ndarray:
    """The rotation at time `t` of the polynomial through `rotations` at `times`: each
    rotation's log relative to ``rotations[base]`` interpolated by Lagrange's polynomial and
    turned back, R(t) = R_b exp(sum_k w_k(t) log(R_b^T R_k)). Two rotations give the geodesic
    (slerp); four around `t` follow a smooth turn's acceleration too (a 5 s sweep's darker
    frame lies 0.39 degrees off the slerp between its neighbours in the median, 0.008 off
    the cubic through four).

    Parameters
    ----------
    rotations : (3, 3) rotation matrices, at least one.
    times : their times, distinct (any unit: frames).
    t : the time to interpolate at (between the middle ones, for a sound polynomial).
    base : the index whose rotation the logs are taken from (the nearest, so that every
        relative turn stays well inside pi).

    Returns
    -------
    (3, 3) float64 rotation.

    Raises
    ------
    UsageError
        For no rotations, a time for each that is missing, repeated or not finite, or a `base`
        outside them.

    Examples
    --------
    A turn accelerating about one axis, angle(t) = t^2 / 10: the cubic through four of its
    rotations is exact in between, the slerp between the middle two is not.

    >>> turn = [rotation_exp(np.array([0.0, s * s / 10.0, 0.0])) for s in (0, 1, 2, 3)]
    >>> mid = rotation_exp(np.array([0.0, 1.5 ** 2 / 10.0, 0.0]))
    >>> cubic = interpolate_rotation(turn, [0, 1, 2, 3], 1.5, base=1)
    >>> slerp = interpolate_rotation(turn[1:3], [1, 2], 1.5)
    >>> [round(math.degrees(angle_between_rad(r, mid)), 4) for r in (cubic, slerp)]
    [0.0, 1.4324]
    """
    ts = np.asarray(times, np.float64).ravel()
    if not rotations or ts.size != len(rotations) or not np.all(np.isfinite(ts)) or \
            np.unique(ts).size != ts.size or not 0 <= base < ts.size:
        raise UsageError(f"interpolate_rotation needs one distinct finite time for each of its "
                         f"{len(rotations)} rotations and a base among them, got times "
                         f"{ts.tolist()} and base {base}")
    rb = np.asarray(rotations[base], np.float64)
    logs = np.array([rotation_log(rb.T @ np.asarray(r, np.float64)) for r in rotations])
    weights = np.ones(ts.size)
    for i in range(ts.size):
        for j in range(ts.size):
            if i != j:
                weights[i] *= (t - ts[j]) / (ts[i] - ts[j])
    return rb @ rotation_exp(weights @ logs)


def angle_between_rad(a: np.ndarray, b: np.ndarray) -> float:
    """The angle of the rotation a^T b, radians (how far apart two orientations are).

    Parameters
    ----------
    a, b : (3, 3) rotations.

    Returns
    -------
    float : the angle in [0, pi], radians.
    """
    c = (np.trace(np.asarray(a).T @ np.asarray(b)) - 1.0) / 2.0
    return math.acos(float(np.clip(c, -1.0, 1.0)))


def kabsch_rotation(a: np.ndarray, b: np.ndarray, weights: np.ndarray | None = None
                    ) -> np.ndarray:
    """The rotation R (3, 3) minimizing sum w |R a_k - b_k|^2 over rays a, b (k, 3).

    Kabsch's SVD solution, about the origin (rays, not points): H = sum w a b^T = U S V^T,
    R = V diag(1, 1, det(V U^T)) U^T. Batched: a, b (m, k, 3) give (m, 3, 3).

    Parameters
    ----------
    a, b : (k, 3) or (m, k, 3) matched unit rays, b ~ R a.
    weights : (k,) or (m, k) non-negative weights, or None for 1.

    Returns
    -------
    (3, 3) or (m, 3, 3) float64 rotation (a proper rotation: det +1).
    """
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    if weights is not None:
        a = a * np.asarray(weights, np.float64)[..., None]
    h = np.swapaxes(a, -1, -2) @ b
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.swapaxes(vt, -1, -2) @ np.swapaxes(u, -1, -2)))
    d = np.where(d == 0, 1.0, d)
    fix = np.ones(h.shape[:-2] + (3,))
    fix[..., 2] = d
    return np.swapaxes(vt, -1, -2) @ (fix[..., :, None] * np.swapaxes(u, -1, -2))


def ransac_rotation(a: np.ndarray, b: np.ndarray, threshold_rad: float,
                    rng: np.random.Generator, iterations: int = 40
                    ) -> tuple[np.ndarray | None, np.ndarray]:
    """A robust rotation with b ~ R a for matched rays a, b (k, 3): (R or None, inlier mask).

    Minimal samples of two rays (one rotation each, batched), the hypothesis with the most rays
    within `threshold_rad` kept, then refitted on its inliers twice (Kabsch).

    Parameters
    ----------
    a, b : (k, 3) matched unit rays.
    threshold_rad : the inlier threshold: the angle between R a and b, radians.
    rng : draws the minimal samples.
    iterations : minimal samples drawn (pairs of one ray twice are dropped).

    Returns
    -------
    rotation : (3, 3) float64 R, or None with fewer than 3 rays or 3 inliers.
    inliers : (k,) bool, the rays within the threshold of the result.
    """
    k = a.shape[0]
    if k < 3:
        return None, np.zeros(k, bool)
    pick = rng.integers(0, k, size=(iterations, 2))
    pick = pick[pick[:, 0] != pick[:, 1]]
    if pick.size == 0:
        return None, np.zeros(k, bool)
    hyp = kabsch_rotation(a[pick], b[pick])                      # (m, 3, 3)
    pred = np.einsum("mij,kj->mki", hyp, a)                       # (m, k, 3)
    cos_t = math.cos(threshold_rad)
    score = (np.einsum("mki,ki->mk", pred, b) > cos_t)
    best = int(np.argmax(score.sum(axis=1)))
    inliers = score[best]
    if np.count_nonzero(inliers) < 3:
        return None, inliers
    r = hyp[best]
    for _ in range(2):
        r = kabsch_rotation(a[inliers], b[inliers])
        inliers = np.einsum("ij,kj->ki", r, a).__mul__(b).sum(axis=1) > cos_t
        if np.count_nonzero(inliers) < 3:
            return None, inliers
    return r, inliers
