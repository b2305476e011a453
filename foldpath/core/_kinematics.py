"""Chain kinematics kernels (private): forward kinematics in the chain's own frame.

Lengths Å, angles radians.
"""

import math

from ._jit import jit


@jit
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@jit
def nerf(lengths, theta, phi, out):
    """Forward kinematics in the local frame B2 (eqs. 3.3-3.6, built the NeRF way).

    Bead 0 at the origin, bead 1 on +x, bead 2 in the xy plane with y > 0.
    lengths (p-1,), theta (p-2,), phi (p-3,), out (p, 3).
    """
    p = lengths.shape[0] + 1
    for c in range(3):
        out[0, c] = 0.0
        out[1, c] = 0.0
    out[1, 0] = lengths[0]
    if p > 2:
        out[2, 0] = lengths[0] - lengths[1] * math.cos(theta[0])
        out[2, 1] = lengths[1] * math.sin(theta[0])
        out[2, 2] = 0.0
    for i in range(3, p):
        bx = out[i - 1, 0] - out[i - 2, 0]
        by = out[i - 1, 1] - out[i - 2, 1]
        bz = out[i - 1, 2] - out[i - 2, 2]
        nb = math.sqrt(bx * bx + by * by + bz * bz)
        bx /= nb
        by /= nb
        bz /= nb
        ax = out[i - 2, 0] - out[i - 3, 0]
        ay = out[i - 2, 1] - out[i - 3, 1]
        az = out[i - 2, 2] - out[i - 3, 2]
        nx, ny, nz = _cross(ax, ay, az, bx, by, bz)
        nn = math.sqrt(nx * nx + ny * ny + nz * nz)
        if nn < 1e-12:  # collinear predecessor: any normal will do, pick one deterministically
            if abs(bx) < 0.9:
                nx, ny, nz = _cross(1.0, 0.0, 0.0, bx, by, bz)
            else:
                nx, ny, nz = _cross(0.0, 1.0, 0.0, bx, by, bz)
            nn = math.sqrt(nx * nx + ny * ny + nz * nz)
        nx /= nn
        ny /= nn
        nz /= nn
        mx, my, mz = _cross(nx, ny, nz, bx, by, bz)
        length = lengths[i - 1]
        th = theta[i - 2]
        ph = phi[i - 3]
        d0 = -length * math.cos(th)
        d1 = length * math.sin(th) * math.cos(ph)
        d2 = length * math.sin(th) * math.sin(ph)
        out[i, 0] = out[i - 1, 0] + d0 * bx + d1 * mx + d2 * nx
        out[i, 1] = out[i - 1, 1] + d0 * by + d1 * my + d2 * ny
        out[i, 2] = out[i - 1, 2] + d0 * bz + d1 * mz + d2 * nz
