"""Synthetic helix-bundle natives of any length, built with the chain kinematics.

Helices of ``helix`` residues (C-alpha θ = 91°, φ = 50°, 3.8 Å bonds) joined by loops of ``loop``
residues whose angles are drawn at random until the new segment clashes with nothing already
placed (every non-bonded pair ≥ ``min_distance`` apart). Used where no real chain of the wanted
size is shipped (benchmarks of scale, tests of the parallel kernel). As a PDB file with its HELIX
records, for ``foldpath fold``::

    python -m foldpath.protein.synthetic 1000 --seed 0 --out SYN1000.pdb
"""

from __future__ import annotations

import math
import sys

import numpy as np

from ..core import geometry as G
from ..errors import ParameterError
from .structure import SSE, Chain, _frozen

__all__ = ["helix_bundle"]


def helix_bundle(p: int, helix: int = 18, loop: int = 4, seed: int = 0,
                 min_distance: float = 4.0, tries: int = 200) -> Chain:
    """A non-clashing chain of ``p`` beads: helices and loops; SSEs a1, a2, … are its helices."""
    if p < 10:
        raise ParameterError("a synthetic bundle needs at least 10 residues")
    if helix < 1 or loop < 0:
        raise ParameterError("a synthetic bundle needs helices of at least 1 residue and loops "
                             "of at least 0")
    if seed < 0:
        raise ParameterError("the seed must be a whole number ≥ 0")
    rng = np.random.default_rng(seed)
    kinds = []
    while len(kinds) < p:
        kinds += ["h"] * helix + ["l"] * loop
    kinds = kinds[:p]
    theta = np.empty(p - 2)
    phi = np.empty(p - 3)
    for i in range(p - 2):  # θ at bead i+1
        theta[i] = math.radians(91.0) if kinds[i + 1] == "h" else math.radians(rng.uniform(100, 130))
    for i in range(p - 3):  # φ about bond i+1 → i+2
        phi[i] = math.radians(50.0) if kinds[i + 1] == "h" and kinds[i + 2] == "h" else rng.uniform(0, 2 * math.pi)
    lengths = np.full(p - 1, 3.8)
    # grow segment by segment, redrawing a loop's angles while the next segment clashes
    seg_starts = [0] + [i for i in range(1, p) if kinds[i] == "l" and kinds[i - 1] == "h"] + [p]
    x = G.local_coords(lengths, theta, phi)
    for a, b in zip(seg_starts[1:-1], seg_starts[2:]):
        for _ in range(tries):
            x = G.local_coords(lengths, theta, phi)
            # every bead of the new segment against every earlier bead two or more apart
            d = np.linalg.norm(x[a:b, None, :] - x[None, :b, :], axis=2)
            sep = np.arange(a, b)[:, None] - np.arange(b)[None, :]
            if d[sep >= 2].min() >= min_distance:
                break
            for i in range(a - 1, min(a + loop + 1, p - 3)):
                if 0 <= i:
                    phi[i] = rng.uniform(0, 2 * math.pi)
            for i in range(max(a - 1, 0), min(a + loop, p - 2)):
                theta[i] = math.radians(rng.uniform(100, 130))
        else:
            raise ParameterError(f"could not place segment {a}-{b} without a clash")
    x = G.local_coords(lengths, theta, phi)
    sses, start = [], None
    for i, k in enumerate(kinds + ["l"]):
        if k == "h" and start is None:
            start = i
        elif k != "h" and start is not None:
            if i - 1 - start >= 3:
                sses.append(SSE(f"a{len(sses) + 1}", start, i - 1))
            start = None
    t, f = G.torsions_from_coords(x)
    return Chain(
        pdb_id=f"SYN{p}", source=f"synthetic helix bundle p={p} seed={seed}", chain_id="A", model=1,
        sequence="A" * p, residue_names=("ALA",) * p, residue_ids=tuple(str(i + 1) for i in range(p)),
        coords=_frozen(x), lengths=_frozen(lengths), theta=_frozen(t), phi=_frozen(f),
        sses=tuple(sses), sse_source="synthetic",
    )


def random_coil(p: int, seed: int = 0, bond: float = 3.8, clear: float = 4.0) -> np.ndarray:
    """C-alpha coordinates (p, 3) of a self-avoiding random coil: bonds of ``bond`` Å in
    directions drawn with ``seed``, each bead at least ``clear`` Å from every earlier bead but its
    neighbour (test and benchmark inputs of the pair kernels)."""
    rng = np.random.default_rng(seed)
    x = np.zeros((p, 3))
    for i in range(1, p):
        while True:
            v = rng.normal(size=3)
            y = x[i - 1] + bond * v / np.linalg.norm(v)
            if i < 2 or np.min(np.sum((x[: i - 1] - y) ** 2, axis=1)) > clear**2:
                break
        x[i] = y
    return x


def main(argv=None) -> int:
    import argparse

    from ..files import exclusive_beside
    from .output import write_chain_pdb

    ap = argparse.ArgumentParser(prog="python -m foldpath.protein.synthetic",
                                 description="Write a synthetic helix-bundle native as a C-alpha PDB file.")
    ap.add_argument("residues", type=int)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--helix", type=int, default=18, help="residues per helix (default 18)")
    ap.add_argument("--loop", type=int, default=4, help="residues per loop (default 4)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    try:
        ch = helix_bundle(a.residues, a.helix, a.loop, a.seed)
    except ParameterError as e:
        print(f"{a.out}: {e}", file=sys.stderr)
        return 2
    try:
        with exclusive_beside(a.out) as tmp:
            write_chain_pdb(ch, tmp)
    except OSError as e:
        print(f"{a.out}: cannot write it ({e.strerror})", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
