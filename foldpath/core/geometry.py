"""Chain geometry: torsions from coordinates (eqs. 4.2-4.4), forward kinematics (eqs. 3.3-3.8),
the extrinsic pose, superposition and RMSD.

Units: Å and radians. θ lies in (0, π], φ in [0, 2π).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import _kinematics as K

__all__ = [
    "bond_lengths",
    "torsions_from_coords",
    "coords_from_torsions",
    "local_coords",
    "pose_rotation",
    "pose_angles",
    "pose_from_coords",
    "superpose",
    "rmsd",
    "split_torsions",
]


def bond_lengths(coords: np.ndarray) -> np.ndarray:
    """Bond lengths λ_i = |b_i − b_{i−1}|.

    Parameters
    ----------
    coords : ndarray, shape (p, 3), Å

    Returns
    -------
    ndarray, shape (p − 1,), Å
    """
    coords = np.asarray(coords, dtype=float)
    return np.linalg.norm(np.diff(coords, axis=0), axis=1)


def torsions_from_coords(coords: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """θ (eq. 4.3) and φ (eq. 4.4) of a chain.

    θ at bead j is π − arccos(v̂_j · v̂_{j+1}); φ about bond j → j+1 is the IUPAC dihedral of
    beads j−1, j, j+1, j+2 mapped to [0, 2π).

    Parameters
    ----------
    coords : ndarray, shape (p, 3), Å, p ≥ 4

    Returns
    -------
    theta : ndarray, shape (p − 2,), radians in (0, π]
    phi : ndarray, shape (p − 3,), radians in [0, 2π)
    """
    x = np.asarray(coords, dtype=float)
    v = np.diff(x, axis=0)
    u = v / np.linalg.norm(v, axis=1)[:, None]
    cos_t = np.clip(np.einsum("ij,ij->i", u[:-1], u[1:]), -1.0, 1.0)
    theta = np.pi - np.arccos(cos_t)
    a, b, c = v[:-2], v[1:-1], v[2:]
    n1 = np.cross(a, b)
    n2 = np.cross(b, c)
    bh = b / np.linalg.norm(b, axis=1)[:, None]
    y = np.einsum("ij,ij->i", bh, np.cross(n1, n2))
    xx = np.einsum("ij,ij->i", n1, n2)
    phi = np.mod(np.arctan2(y, xx), 2.0 * np.pi)
    phi[phi >= 2.0 * np.pi] = 0.0
    return theta, phi


def local_coords(lengths: np.ndarray, theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Bead positions in the chain's own frame B2 (bead 1 at the origin, bead 2 on +x).

    Parameters
    ----------
    lengths : ndarray, shape (p − 1,), Å
    theta : ndarray, shape (p − 2,), radians
    phi : ndarray, shape (p − 3,), radians

    Returns
    -------
    ndarray, shape (p, 3), Å
    """
    # contiguous and writeable: numba compiles nerf once more for every read-only argument
    lengths, theta, phi = (np.require(a, dtype=float, requirements=("C", "W"))
                           for a in (lengths, theta, phi))
    p = lengths.shape[0] + 1
    if theta.shape != (p - 2,) or phi.shape != (p - 3,):
        raise ValueError(
            f"need p−2 θ and p−3 φ for {p} beads, got {theta.shape[0]} and {phi.shape[0]}"
        )
    out = np.empty((p, 3))
    K.nerf(lengths, theta, phi, out)
    return out


def pose_rotation(kappa: np.ndarray) -> np.ndarray:
    """Rotation J(κ) of eq. 3.8, read as J = R_x(κ3) · R_z(κ1) · R_y(κ2).

    The matrix printed in the thesis is not orthogonal: its first column has the signs of the
    ``s2`` terms swapped. Its other entries are exactly those of R_x(κ3) R_z(κ1) R_y(κ2), which is
    the reading foldpath takes (the first row and the middle column agree with eq. 3.8).

    Parameters
    ----------
    kappa : ndarray, shape (3,), radians

    Returns
    -------
    ndarray, shape (3, 3), orthonormal with determinant 1
    """
    k1, k2, k3 = np.asarray(kappa, dtype=float)
    c1, s1 = np.cos(k1), np.sin(k1)
    c2, s2 = np.cos(k2), np.sin(k2)
    c3, s3 = np.cos(k3), np.sin(k3)
    return np.array(
        [
            [c1 * c2, -s1, c1 * s2],
            [s1 * c2 * c3 + s2 * s3, c1 * c3, s1 * s2 * c3 - c2 * s3],
            [s1 * s3 * c2 - s2 * c3, c1 * s3, s1 * s2 * s3 + c2 * c3],
        ]
    )


def pose_angles(rotation: np.ndarray) -> np.ndarray:
    """Inverse of :func:`pose_rotation`: κ with J(κ) = rotation, κ1 ∈ [−π/2, π/2]."""
    r = np.asarray(rotation, dtype=float)
    k1 = np.arcsin(np.clip(-r[0, 1], -1.0, 1.0))
    k2 = np.arctan2(r[0, 2], r[0, 0])
    k3 = np.arctan2(r[2, 1], r[1, 1])
    return np.array([k1, k2, k3])


def _kabsch(mobile: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R and translation t minimising |mobile @ R.T + t − target|."""
    tc = target.mean(axis=0)
    return _kabsch_centred(mobile, tc, target - tc)


def _kabsch_centred(mobile: np.ndarray, tc: np.ndarray, centred: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_kabsch` onto a target given by its centroid ``tc`` and ``centred`` = target − tc."""
    mc = mobile.mean(axis=0)
    h = (mobile - mc).T @ centred
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    corr = np.diag([1.0, 1.0, d])
    rot = vt.T @ corr @ u.T
    return rot, tc - mc @ rot.T


def pose_from_coords(coords: np.ndarray) -> np.ndarray:
    """Extrinsic pose (b_1, κ) that places the chain's local frame onto ``coords``.

    Returns
    -------
    ndarray, shape (6,): b_1 (Å) then κ (radians)
    """
    x = np.asarray(coords, dtype=float)
    theta, phi = torsions_from_coords(x)
    local = local_coords(bond_lengths(x), theta, phi)
    rot, _ = _kabsch(local, x)
    return np.concatenate([x[0], pose_angles(rot)])


def coords_from_torsions(
    lengths: np.ndarray,
    theta: np.ndarray,
    phi: np.ndarray,
    pose: np.ndarray | None = None,
) -> np.ndarray:
    """World coordinates from (λ, θ, φ) and the extrinsic pose (eq. 3.7).

    Parameters
    ----------
    lengths : ndarray, shape (p − 1,), Å
    theta : ndarray, shape (p − 2,), radians
    phi : ndarray, shape (p − 3,), radians
    pose : ndarray, shape (6,), optional
        b_1 (Å) and κ (radians); the local frame B2 when omitted.

    Returns
    -------
    ndarray, shape (p, 3), Å
    """
    local = local_coords(lengths, theta, phi)
    if pose is None:
        return local
    pose = np.asarray(pose, dtype=float)
    return local @ pose_rotation(pose[3:]).T + pose[:3]


def superpose(mobile: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``mobile`` moved rigidly onto ``target`` (Kabsch, no reflection); shapes (p, 3), Å."""
    mobile = np.asarray(mobile, dtype=float)
    target = np.asarray(target, dtype=float)
    rot, t = _kabsch(mobile, target)
    return mobile @ rot.T + t


def superposer(target: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """``superpose(·, target)`` as a function of the mobile coordinates alone, the target's
    centroid computed once (the same numbers as :func:`superpose`, for many frames onto one
    native)."""
    target = np.asarray(target, dtype=float)
    tc = target.mean(axis=0)
    centred = target - tc

    def onto(mobile: np.ndarray) -> np.ndarray:
        mobile = np.asarray(mobile, dtype=float)
        rot, t = _kabsch_centred(mobile, tc, centred)
        return mobile @ rot.T + t

    return onto


def rmsd(a: np.ndarray, b: np.ndarray, align: bool = True) -> float:
    """C-alpha RMSD in Å between two (p, 3) arrays, after optimal superposition by default."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if align:
        a = superpose(a, b)
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


def split_torsions(w: np.ndarray, n_theta: int) -> tuple[np.ndarray, np.ndarray]:
    """Split a torsion state w = [θ…, φ…] into (θ, φ)."""
    w = np.asarray(w, dtype=float)
    return w[..., :n_theta], w[..., n_theta:]
