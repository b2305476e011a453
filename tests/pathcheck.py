"""An independent check of a written pathway: plain numpy, no code shared with the kernels.

Reads the MODEL blocks of a trajectory.pdb, and for every pair of consecutive frames measures

* the largest C-alpha move after optimal superposition (Kabsch), and in the frame where the
  first three C-alphas are held fixed;
* the closest approach of any two C-alphas at least ``min_sep`` apart along the chain while the
  chain moves along the straight torsion-space segment between the two frames, walked in
  ``substeps`` sub-steps, each rebuilt from bond lengths, bond angles and dihedrals by its own
  NeRF.
"""

from __future__ import annotations

import numpy as np


def read_models(path) -> list[np.ndarray]:
    """C-alpha coordinates (p, 3) of every MODEL in a PDB file (fixed columns, no Biopython)."""
    models, cur = [], []
    with open(path) as fh:
        for line in fh:
            rec = line[:6]
            if rec.startswith("ATOM") and line[12:16].strip() == "CA":
                cur.append((float(line[30:38]), float(line[38:46]), float(line[46:54])))
            elif rec.startswith("ENDMDL"):
                models.append(np.array(cur))
                cur = []
    if cur:
        models.append(np.array(cur))
    return models


def kabsch_max_move(a: np.ndarray, b: np.ndarray) -> float:
    """Largest |a_i − b_i| after superposing a on b (rotation + translation, least squares)."""
    ca, cb = a.mean(0), b.mean(0)
    h = (a - ca).T @ (b - cb)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    moved = (a - ca) @ r.T + cb
    return float(np.max(np.linalg.norm(moved - b, axis=1)))


def internal(x: np.ndarray):
    """Bond lengths (p−1,), bond angles at beads 1…p−2 (radians, between bonds) and dihedrals."""
    v = np.diff(x, axis=0)
    lengths = np.linalg.norm(v, axis=1)
    u = v / lengths[:, None]
    angle = np.arccos(np.clip(-(u[:-1] * u[1:]).sum(1), -1.0, 1.0))  # the angle at the bead
    n1 = np.cross(u[:-2], u[1:-1])
    n2 = np.cross(u[1:-1], u[2:])
    m = np.cross(n1, u[1:-1])
    dihedral = np.arctan2((m * n2).sum(1), (n1 * n2).sum(1))
    return lengths, angle, dihedral


def build(lengths, angle, dihedral) -> np.ndarray:
    """NeRF in the head frame: bead 0 at the origin, bead 1 on +x, bead 2 in the xy plane.

    Inputs (..., p−1), (..., p−2), (..., p−3); leading axes are a batch. Returns (..., p, 3).
    """
    lengths, angle, dihedral = np.asarray(lengths), np.asarray(angle), np.asarray(dihedral)
    batch = lengths.shape[:-1]
    p = lengths.shape[-1] + 1
    x = np.zeros(batch + (p, 3))
    x[..., 1, 0] = lengths[..., 0]
    x[..., 2, 0] = lengths[..., 0] - lengths[..., 1] * np.cos(angle[..., 0])
    x[..., 2, 1] = lengths[..., 1] * np.sin(angle[..., 0])
    for i in range(3, p):
        a, b, c = x[..., i - 3, :], x[..., i - 2, :], x[..., i - 1, :]
        bc = c - b
        bc /= np.linalg.norm(bc, axis=-1, keepdims=True)
        n = np.cross(b - a, bc)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        m = np.cross(n, bc)
        ang, tor, r = angle[..., i - 2, None], dihedral[..., i - 3, None], lengths[..., i - 1, None]
        x[..., i, :] = c + r * (-np.cos(ang) * bc + np.sin(ang) * np.cos(tor) * m
                                + np.sin(ang) * np.sin(tor) * n)
    return x


def closest_pair(x: np.ndarray, min_sep: int) -> np.ndarray:
    """Closest distance between beads ≥ min_sep apart, for each conformation in (..., p, 3)."""
    p = x.shape[-2]
    best = np.full(x.shape[:-2], np.inf)
    for s in range(min_sep, p):
        d = np.linalg.norm(x[..., s:, :] - x[..., :-s, :], axis=-1).min(axis=-1)
        best = np.minimum(best, d)
    return best


def check_path(models: list[np.ndarray], substeps: int = 10, min_sep: int = 2) -> dict:
    """Per step: largest move (superposed; head frame) and closest swept non-bonded approach."""
    moves = np.array([kabsch_max_move(a, b) for a, b in zip(models[:-1], models[1:])])
    la, aa, da = (np.stack(v) for v in zip(*(internal(m) for m in models)))
    head = build(la, aa, da)
    head_moves = np.linalg.norm(head[1:] - head[:-1], axis=-1).max(axis=-1)
    dd = (da[1:] - da[:-1] + np.pi) % (2 * np.pi) - np.pi  # a step turns a dihedral far less than π
    closest = np.full(len(models) - 1, np.inf)
    chunk = max(1, 20000 // (substeps * max(1, la.shape[1])))
    for lo in range(0, len(models) - 1, chunk):
        hi = min(lo + chunk, len(models) - 1)
        t = (np.arange(1, substeps + 1) / substeps)[None, :, None]
        lt = la[lo:hi, None] + t * (la[lo + 1:hi + 1, None] - la[lo:hi, None])
        at = aa[lo:hi, None] + t * (aa[lo + 1:hi + 1, None] - aa[lo:hi, None])
        dt = da[lo:hi, None] + t * dd[lo:hi, None]
        closest[lo:hi] = closest_pair(build(lt, at, dt), min_sep).min(axis=1)
    return {"max_move": moves, "head_move": head_moves, "closest": closest}
