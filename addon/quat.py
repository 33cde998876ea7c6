"""Vectorised quaternion helpers (w, x, y, z) for converting Blender's channels.

Only representation changes live here (matrix <-> quaternion, composition with the fixed
rest rotations); all of onbeat's numerics run in Rust.
"""

import numpy as np


def normalize(q):
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def conjugate(q):
    out = q.copy()
    out[..., 1:] *= -1.0
    return out


def multiply(a, b):
    """Hamilton product a * b, broadcasting."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        axis=-1,
    )


def rotate(q, v):
    """Rotates vectors v (..., 3) by unit quaternions q (..., 4), broadcasting."""
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def from_matrix(m):
    """Unit quaternions from rotation matrices (..., 3, 3); any scale in the columns is
    divided out first. Shepperd's method: the branch with the largest diagonal term keeps
    the division well conditioned."""
    m = m / np.linalg.norm(m, axis=-2, keepdims=True)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    q = np.empty((m.shape[0], 4))
    t = np.stack((m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2], m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]), axis=1)
    k = np.argmax(t, axis=1)
    for case in range(4):
        s = k == case
        if not s.any():
            continue
        r = m[s]
        if case == 0:
            w = 0.5 * np.sqrt(1.0 + r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2])
            f = 0.25 / w
            q[s] = np.stack(
                (
                    w,
                    (r[:, 2, 1] - r[:, 1, 2]) * f,
                    (r[:, 0, 2] - r[:, 2, 0]) * f,
                    (r[:, 1, 0] - r[:, 0, 1]) * f,
                ),
                1,
            )
        elif case == 1:
            x = 0.5 * np.sqrt(max_zero(1.0 + r[:, 0, 0] - r[:, 1, 1] - r[:, 2, 2]))
            f = 0.25 / x
            q[s] = np.stack(
                (
                    (r[:, 2, 1] - r[:, 1, 2]) * f,
                    x,
                    (r[:, 0, 1] + r[:, 1, 0]) * f,
                    (r[:, 0, 2] + r[:, 2, 0]) * f,
                ),
                1,
            )
        elif case == 2:
            y = 0.5 * np.sqrt(max_zero(1.0 - r[:, 0, 0] + r[:, 1, 1] - r[:, 2, 2]))
            f = 0.25 / y
            q[s] = np.stack(
                (
                    (r[:, 0, 2] - r[:, 2, 0]) * f,
                    (r[:, 0, 1] + r[:, 1, 0]) * f,
                    y,
                    (r[:, 1, 2] + r[:, 2, 1]) * f,
                ),
                1,
            )
        else:
            z = 0.5 * np.sqrt(max_zero(1.0 - r[:, 0, 0] - r[:, 1, 1] + r[:, 2, 2]))
            f = 0.25 / z
            q[s] = np.stack(
                (
                    (r[:, 1, 0] - r[:, 0, 1]) * f,
                    (r[:, 0, 2] + r[:, 2, 0]) * f,
                    (r[:, 1, 2] + r[:, 2, 1]) * f,
                    z,
                ),
                1,
            )
    return normalize(q).reshape(shape + (4,))


def max_zero(x):
    return np.maximum(x, 0.0)


def continuous(q):
    """Flips signs along axis 0 (frames) so that consecutive quaternions lie on the same
    hemisphere: q and -q are one rotation, but interpolating F-curves between them is not."""
    q = q.copy()
    for i in range(1, q.shape[0]):
        dot = np.sum(q[i] * q[i - 1], axis=-1)
        q[i][dot < 0.0] *= -1.0
    return q
