"""What the chain driver's kernels take and share: named constants, parameter records, state.

Parameters travel as a few named tuples (numba compiles attribute access on them) instead of a
wall of positionals; the loop's scalars live in one structured record (``DRIVER_STATE``) that
every piece of the loop reads and updates by name.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

SLIDE_GAP = 1.0  # Å: pairs this close (surface gap) are the contacts a sliding step keeps
NEAR_SKIN = 8.0  # Å: the near list holds the pairs within ρ_m + ρ_j + this of its build state
# capacity of the close-pair lists (the swept guard's near pairs, the near and tight lists):
# this many pairs per bead (or every pair of a short chain). Beads at least ρ_m + ρ_j apart can
# have only a few dozen neighbours within a list's reach; a list that would overflow is not used
# (the swept guard then gives no certificate and halves; the near list says "too many")
PAIRS_PER_BEAD = 48
# θ is kept in [THETA_MARGIN, π − THETA_MARGIN] (radians) wherever a step is taken: at θ = 0 or
# π the bond angle is straight and the next torsion undefined (NeRF's frame degenerates)
THETA_MARGIN = 1e-4

# the stall test (``_driver._stall_verdict``), as fractions of what it compares:
# a step moved "the full bead cap" when its largest bead move was at least this share of the cap
# (``_motion.cap_bead_move`` shrinks a step to at most the cap, so a capped step lands below it)
FULL_CAP_SHARE = 0.9
# a crawl: the lowest γ so far fell by at least this share of stall_fraction over the window
CRAWL_FRACTION = 0.05
# ... while more than this share of the window's steps were limited (halved or at the cap)
CRAWL_LIMITED = 0.5

# columns of Records.series, one row per accepted step (``integrate.SERIES_COLUMNS`` names them)
SER_GAMMA = 0  # γ (deg²)
SER_LOG_BETA = 1  # log β
SER_LOG_PHI_HAT = 2  # log φ̂
SER_PHI_CHECK = 3  # φ̌
SER_K = 4  # the adaptive exponent k
SER_Q = 5  # fraction of the tracked contacts formed
SER_HALVINGS = 6  # how often the collision guard halved the step into this state
SER_MOVE = 7  # largest superposed bead move of the step (Å)
SER_CLEARANCE = 8  # the swept guard's certified clearance (Å; NaN without continuous motion)
SERIES_NAMES = ("gamma", "log_beta", "log_phi_hat", "phi_check", "k", "Q", "halvings",
                "max_move", "swept_clearance")  # in column order

# columns of Records.esc_rec, one row per escape attempt (``integrate._chain_run`` names them)
ER_STEP = 0  # the step of the stall it left
ER_STRATEGY = 1  # the strategy tried (ESCAPE_*; under auto the one auto chose)
ER_GAMMA_BEFORE = 2  # γ at that stall
ER_GAMMA_AFTER = 3  # γ at the next stall, or at the end of the run
ER_ACCEPTED = 4  # 1.0 kept (it lay lower), 0.0 rolled back
ER_WORK = 5  # while it runs, the work counter at its start; then the work it spent
N_ESCAPE_COLUMNS = 6

# run status
CONVERGED = 0
MAX_STEPS = 1
STUCK = 2
STALLED = 3
NUMERICAL = 4

MAX_WORK = 5  # the work budget (path steps and rolled-back attempts) ran out
CANCELLED = 6  # the caller set the state's ``stop`` field while the run went on (another thread)

# escape strategies
ESCAPE_NONE = 0
ESCAPE_RANDOM_WALK = 1
ESCAPE_FLIP = 2
ESCAPE_AUTO = 3  # flip first; after rolled-back attempts, a random walk, then k
ESCAPE_K = 4  # double k at a stall: attraction must outweigh the repulsive terms (Appendix A)
K_RELAX_AFTER = 2  # under ESCAPE_K, a step that needed more halvings than this halves k

# step rules (method §3)
RULE_NORMALIZED = 0
RULE_FIXED = 1
RULE_CLIPPED = 2
RULE_LEVER = 3

# pair-loop modes
PAIRS_SERIAL = 0
PAIRS_BLOCKED = 1
PAIRS_PARALLEL = 2

# stall verdicts
PROGRESS = 0
CRAWL = 1
STALL = 2

# the chain: bond lengths (Å), radii (Å), number of θ, smallest |i − j| in β, φ wrapped; the
# attraction's per-angle weights in γ (angle_weight, empty: all 1) and its contact tier
# (_apf.contact_term): bead pairs go_i, go_j pulled towards their goal distances go_d0 (Å) with
# weights go_eps, scaled by go_scale (deg²/Å²; 0: no contact tier), with the range go_range (Å;
# 0: none, the harmonic tier)
Geometry = namedtuple("Geometry", "lengths radii n_theta min_sep wrap_phi angle_weight go_i go_j "
                                  "go_d0 go_eps go_scale go_range")
# how a step is taken (radians; γ in deg²); rmsd_tol (Å, ≤ 0 off): convergence also needs the
# superposed C-alpha RMSD to the goal conformation below it
Stepping = namedtuple("Stepping", "rule step_cap near_goal dt gamma_tol max_steps max_halvings reach "
                                  "rmsd_tol")
# continuous motion: bead cap (Å, ≤ 0 off), sub-step (Å), lever power, barrier margin (Å), and
# slide_after: a step the guard halves more often than this slides instead
Motion = namedtuple("Motion", "bead_cap sub_len lever_power margin slide_after")
# stall test and escapes; auto_order: the strategies auto tries at one stall, in turn
# max_work: steps of the path and of rolled-back attempts together (≤ 0: no bound)
Escapes = namedtuple("Escapes", "stall_window stall_fraction strategy max_escapes walk_steps "
                                "walk_sigma n_flip seed crawl_windows auto_order max_work")
# what is tracked: contact pairs and cutoff (Å), frame stride, extrinsic pose (eq. 3.13)
Tracking = namedtuple("Tracking", "contact_i contact_j cutoff frame_stride pose0 pose_goal pose_rate")
# pair loop (mode, block bounds) and partial information / noisy readings (Ch. 3)
Sensing = namedtuple("Sensing", "pair_mode bounds partial mu noise_std k_rob")
# the outputs the caller allocates; ``state`` is a (1,) DRIVER_STATE array the kernel works in.
# The caller owns it because a numba record taken from an array does not keep that array alive:
# an array allocated inside the kernel is freed right after ``st = state[0]`` (its last use) and
# ``st`` then points into freed memory that later allocations reuse (numba issue #9698)
Records = namedtuple("Records", "series frames frame_steps frame_pose first_step esc_rec "
                                "angle_path counts state")

# the loop's scalars, updated in place by every piece of the loop
DRIVER_STATE = np.dtype([
    ("s", np.int64), ("n_frames", np.int64), ("n_esc", np.int64), ("work", np.int64),
    ("window_start", np.int64), ("walk_left", np.int64), ("pending", np.int64),
    ("tries_here", np.int64), ("crawl_left", np.int64), ("halvings", np.int64),
    ("status", np.int64), ("snap_step", np.int64), ("snap_frames", np.int64),
    ("k", np.float64), ("S", np.float64), ("least", np.float64), ("gamma", np.float64),
    ("move", np.float64), ("clearance", np.float64), ("snap_k", np.float64),
    ("snap_gamma", np.float64),
    ("blocked", np.int64),  # 0 or 1; every field 8 bytes, so every field is aligned
    ("n_near", np.int64),  # pairs on the near list (wk.near); −1 not built, −2 too many
    ("near_eff", np.float64),  # Å the near list is good for at this state; NaN: not yet measured
    # Å no bead has moved since the near list's state, under one rigid alignment (the steps'
    # superposed largest moves added up, or a direct superposition); inf: unknown
    ("near_drift", np.float64),
    ("n_tight", np.int64),  # pairs on this state's tight list (wk.tight); −1 none
    ("pair_pending", np.int64),  # 1: the trial passed the guard, its pair term not yet computed
    # written by the caller only, from another thread while the run goes on: nonzero ends the
    # run (status CANCELLED) at its next step; ``work`` above is what that caller reads meanwhile
    ("stop", np.int64),
    # written by the caller only: when > 0, the threads the parallel pair loop uses from the next
    # step on (the result is bitwise the same for any count, _pairs); 0 leaves them as they are
    ("threads", np.int64),
], align=True)
