"""foldpath.core: the shared numerics (numpy + numba only).

Knows nothing of proteins or robots: chain geometry, the log-domain APF and the integrator that
both the protein and the robotics subpackages drive. Units: Å and radians; γ in deg² (method §2).
"""

from .geometry import (
    bond_lengths,
    coords_from_torsions,
    local_coords,
    pose_from_coords,
    rmsd,
    superpose,
    torsions_from_coords,
)
from .integrate import ChainRun, EscapePolicy, StepRule, run_chain
from .potential import ChainPotential, adapt_k, sharpen, sigma

__all__ = [
    "bond_lengths", "coords_from_torsions", "local_coords", "pose_from_coords", "rmsd",
    "superpose", "torsions_from_coords", "ChainRun", "EscapePolicy", "StepRule", "run_chain",
    "ChainPotential", "adapt_k", "sharpen", "sigma",
]
