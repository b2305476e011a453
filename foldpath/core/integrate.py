"""The gradient-flow driver: step rule, collision guard, stall detection, escapes, records.

One call runs the whole path inside numba (``_driver.drive_chain``); this module validates the
input, allocates the records and returns a :class:`ChainRun`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from . import _driver, _free, _pairs, _split
from . import _records as R
from ._kinematics import nerf
from ._motion import MAX_SUBSTEPS, Sweep, superposed_max_move, swept_clearance

__all__ = ["StepRule", "EscapePolicy", "ContactTier", "ChainRun", "RunControl", "run_chain",
           "straight_join", "STATUS", "ESCAPES"]

STATUS = {
    R.CONVERGED: "converged",
    R.MAX_STEPS: "max_steps",
    R.MAX_WORK: "max_work",
    R.STUCK: "stuck",
    R.STALLED: "stalled",
    R.NUMERICAL: "numerical_error",
    R.CANCELLED: "cancelled",
}
ESCAPES = {
    "none": R.ESCAPE_NONE,
    "random-walk": R.ESCAPE_RANDOM_WALK,
    "flip": R.ESCAPE_FLIP,
    "auto": R.ESCAPE_AUTO,
    "k": R.ESCAPE_K,
}
RULES = {"normalized": R.RULE_NORMALIZED, "fixed": R.RULE_FIXED, "clipped": R.RULE_CLIPPED,
         "lever": R.RULE_LEVER}
PARALLEL_FROM = 200  # beads; smaller chains run the plain serial pair loop (faster there), longer
# ones the blocked row kernel
SERIES_COLUMNS = R.SERIES_NAMES  # ChainRun.series, the kernel's columns R.SER_* in order


@dataclass(frozen=True)
class StepRule:
    """How a step is taken (method §3).

    rule : "normalized" (default: max |Δw_i| = min(step_deg, near_goal·√γ) degrees along
        −∇ log φ̂), "fixed" (the literal first-order rule Δw = −dt ∇φ̌, radians) or "clipped"
        (−∇ log φ̂ scaled so that its attractive part moves the largest angle by the cap, each
        angle then clipped to ±cap: one near-touching pair does not throttle the whole chain,
        which matters from a few hundred beads on) or "lever" (clipped, and every angle's cap
        scaled by min(1, reach / the lever arm it swings; reach 30 Å by default), so no bead moves
        much more than step_deg × reach per step however long the chain).
    gamma_tol : convergence when γ < gamma_tol (deg²).
    rmsd_tol : Å; > 0: convergence also needs the C-alpha RMSD to the goal conformation (after
        superposition) below it. On a long chain γ < 1 deg² summed over all angles can still leave
        several Å through the lever arms; the last few Å then cost a few steps. 0: γ alone (the
        thesis's stop).
    max_halvings : the collision guard halves an overlapping step at most this often.
    bead_cap : Å; > 0 makes the path a continuous motion: every step is shrunk until no bead
        moves more than this after superposing the two conformations, and is accepted only when
        the whole straight torsion-space motion between them is certified free of overlap
        (sub-steps of at most ``sub_step`` Å, see ``_motion``). 0: the thesis's rule, which checks
        the end of each step only.
    sub_step : Å, the largest bead move between two sub-points of the swept guard. With a bead
        cap the barrier (β and the end-of-step check) uses radii + sub_step/2, so pairs rest a
        sub-step beyond the 2ρ that the motion guarantees and can slide past each other.
    lever_power : the descent direction's angle i is divided by (its lever norm)^lever_power, so
        angles that swing many beads far move less (0: the plain gradient).
    slide_after : under a bead cap, a step the guard halves more often than this is replaced by
        the sliding step along the contacts it presses on, if that is taken with fewer halvings.
    """

    rule: str = "normalized"
    step_deg: float = 1.0
    near_goal: float = 0.2
    dt: float = 1.0
    gamma_tol: float = 1.0
    max_steps: int = 5000
    max_halvings: int = 30
    reach: float = 30.0  # Å, the lever rule's swing scale
    bead_cap: float = 0.0
    sub_step: float = 0.25
    lever_power: float = 0.0
    rmsd_tol: float = 0.0
    slide_after: int = 6

    def __post_init__(self):
        if self.rule not in RULES:
            raise ValueError(f"unknown step rule {self.rule!r} ({', '.join(RULES)})")
        for name in ("step_deg", "near_goal", "dt", "gamma_tol", "sub_step", "reach"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} must be finite and > 0, not {getattr(self, name)!r}")
        for name in ("bead_cap", "lever_power", "rmsd_tol"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise ValueError(f"{name} must be finite and ≥ 0, not {getattr(self, name)!r}")
        for name in ("max_steps", "max_halvings", "slide_after"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be ≥ 0, not {getattr(self, name)!r}")

    @property
    def barrier_margin(self) -> float:
        """Å added to every pair's ρ_m + ρ_j in the barrier (not in the guarantee): one sub-step
        under the continuous rule, 0 under the thesis's."""
        return self.sub_step if self.bead_cap > 0 else 0.0


@dataclass(frozen=True)
class EscapePolicy:
    """Stall detection and local-minimum escape.

    A run is stalled when γ fell by less than ``stall_fraction`` over the last ``stall_window``
    steps. Then, unless ``strategy`` is "none": "random-walk" walks ``walk_steps`` guarded steps
    of at most ``walk_step_deg`` per angle along one random direction (Barraquand & Latombe), then
    descends again; "flip" aims the ``n_flip`` φ most blocked by the repulsive tier at their goal
    ± 360°, i.e. round the other side of the circle; "auto" flips first and alternates with a
    random walk after an attempt that was rolled back; "k" doubles k (Appendix A's aim: the
    attraction must outweigh the ~p²/2 repulsive terms, which on long chains balance it well
    before the goal) and, while it is active, halves k again after a step the collision guard had
    to halve more than twice (never below the φ̂ > 1 floor), so the repulsive tier can steer round
    the obstacle. "k" with a short window (20 steps) is what folds chains of 1000 beads. An
    escape is kept when the next stall lies lower than the one it left, else the path is rolled
    back to the stall and the plain descent goes on for a window before another is tried.
    auto_order : the strategies "auto" tries at one stall, in turn, after each rolled-back one.
    crawl_windows : a window in which γ fell less than stall_fraction while the collision guard
        halved most steps is a crawl past an obstacle, not a minimum: up to this many such windows
        in a row are given to the plain descent before it counts as a stall (0: every such window is a stall).
    max_work : the run ends (status "max_work", at its last stall if inside a failed attempt)
        once the steps of the path and of rolled-back attempts together reach this (0: no bound;
        without it every attempt may spend what is left of max_steps again).
    """

    strategy: str = "random-walk"
    stall_window: int = 100
    stall_fraction: float = 0.01
    max_escapes: int = 40
    walk_steps: int = 60
    walk_step_deg: float = 1.0
    n_flip: int = 3
    seed: int = 0
    crawl_windows: int = 0
    auto_order: tuple = ("flip", "random-walk")
    max_work: int = 0

    def __post_init__(self):
        if self.max_work < 0:
            raise ValueError("max_work must be ≥ 0 (0: no bound)")
        if self.strategy not in ESCAPES:
            raise ValueError(f"unknown escape strategy {self.strategy!r}: {', '.join(ESCAPES)}")
        if not self.auto_order or any(a not in ESCAPES or a in ("auto", "none") for a in self.auto_order):
            raise ValueError(f"auto_order takes strategies of {', '.join(ESCAPES)} but auto and none")
        if self.stall_window < 1:
            raise ValueError(f"stall_window must be ≥ 1, not {self.stall_window!r}")
        if not 0 <= self.stall_fraction < 1:
            raise ValueError(f"stall_fraction must lie in [0, 1), not {self.stall_fraction!r}")
        if not (math.isfinite(self.walk_step_deg) and self.walk_step_deg > 0):
            raise ValueError(f"walk_step_deg must be finite and > 0, not {self.walk_step_deg!r}")
        for name in ("seed", "walk_steps", "n_flip", "max_escapes", "crawl_windows"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be ≥ 0, not {getattr(self, name)!r}")


@dataclass(frozen=True)
class ContactTier:
    """A contact tier in the attraction: a = γ + scale · Σ_c ε_c f_c(d_c), f_c = (d_c − d⁰_c)²
    (harmonic, ``range`` 0) or r² ln(1 + ((d_c − d⁰_c)/r)²) with the range r = ``range`` > 0.

    Each listed bead pair c is pulled towards its goal distance d⁰_c, so the potential sees the
    native contacts themselves and not only the angles: a pair with a large weight ε_c pulls its
    part of the chain together harder. a vanishes only at the goal conformation (where every
    d_c = d⁰_c and γ = 0), so the APF keeps its single minimum there.

    pairs : ndarray (c, 2) int, bead indices.
    distances : ndarray (c,), Å, the goal distances d⁰.
    weights : ndarray (c,), the ε_c (≥ 0).
    scale : deg²/Å², the tier's weight against γ (> 0).
    range : Å, the contacts' range r (finite, ≥ 0; 0: none, the harmonic tier). With a range a
        contact's force is bounded (by r, at |d − d⁰| = r): a region's pull grows with how many
        contacts it has and how strong, not with how far they still are from native.
    """

    pairs: np.ndarray
    distances: np.ndarray
    weights: np.ndarray
    scale: float
    range: float = 0.0

    def __post_init__(self):
        c = np.asarray(self.pairs).reshape(-1, 2).shape[0]
        if np.asarray(self.distances).shape != (c,) or np.asarray(self.weights).shape != (c,):
            raise ValueError("a contact tier needs one distance and one weight per pair")
        if not (self.scale > 0 and np.all(np.asarray(self.weights) >= 0)
                and np.all(np.isfinite(self.distances))):
            raise ValueError("a contact tier's scale must be > 0, its weights ≥ 0, its distances finite")
        if not (math.isfinite(self.range) and self.range >= 0):
            raise ValueError("a contact tier's range must be finite and ≥ 0 Å (0: harmonic)")


@dataclass
class ChainRun:
    """Everything a run recorded.

    series : dict of arrays, shape (steps + 1,) each: gamma (deg²), log_beta, log_phi_hat,
        phi_check, k, Q (fraction of tracked contacts within the cutoff), halvings.
    frames : ndarray (F, n) torsion states (radians) at ``frame_steps``; poses (F, 6).
    first_step : ndarray (n_contacts,), first step each tracked contact was within the cutoff,
        −1 if never.
    escapes : list of dicts (step, strategy, gamma_before, gamma_after, accepted, work_steps).
    """

    status: str
    steps: int
    work_steps: int
    final_gamma: float
    series: dict
    frames: np.ndarray
    frame_steps: np.ndarray
    poses: np.ndarray
    first_step: np.ndarray
    escapes: list = field(default_factory=list)
    angle_path: np.ndarray | None = None  # Σ |Δw_i| over the accepted steps, radians
    collisions: int = 0  # overlaps that started (only counted with noisy readings)
    robot_k: np.ndarray | None = None  # each robot's k with partial information

    @property
    def final_w(self) -> np.ndarray:
        return self.frames[-1]

    @property
    def k_final(self) -> float:
        return float(self.series["k"][-1])


def run_chain(
    start: np.ndarray,
    goal: np.ndarray,
    lengths: np.ndarray,
    radii: np.ndarray,
    *,
    contacts: np.ndarray | None = None,
    cutoff: float = 7.0,
    beta_separation: int = 2,
    wrap_phi: bool = False,
    rule: StepRule = StepRule(),
    escape: EscapePolicy = EscapePolicy(strategy="none"),
    frame_stride: int = 1,
    start_pose: np.ndarray | None = None,
    goal_pose: np.ndarray | None = None,
    pose_rate: float = 0.05,
    parallel: bool | None = None,
    sensing: np.ndarray | float | None = None,
    noise_std: float = 0.0,
    contact_tier: ContactTier | None = None,
    angle_weights: np.ndarray | None = None,
    control: RunControl | None = None,
) -> ChainRun:
    """Drive a chain from ``start`` to ``goal`` torsions on the APF, all steps in one numba call.

    Parameters
    ----------
    start, goal : ndarray, shape (2p − 5,), radians, [θ…, φ…]
    lengths : ndarray, shape (p − 1,), Å
    radii : ndarray, shape (p,), Å
    contacts : ndarray, shape (c, 2), int, optional
        Bead pairs whose first approach within ``cutoff`` (Å) is recorded, with Q(t).
    beta_separation : pairs j − m ≥ this enter β and the collision guard (not the native-contact
        rule, which is the protein layer's).
    frame_stride : keep the torsion state every this many steps (and the last one).
    start_pose, goal_pose : ndarray (6,), extrinsic pose (b_1 Å, κ rad) for eq. 3.13.
    parallel : the pair loop in fixed blocks over all threads (True), the same blocks on one
        thread (False, bitwise the same path), or chosen by size (None: the plain serial loop
        under PARALLEL_FROM beads, the blocks on one thread from there on: the vectorised row
        kernel makes a 1181-bead pair term 0.5-0.7 ms, and two threads' region launches cost
        about what they share up to a few thousand beads; the second core runs the fallback's
        unfolding alongside instead, ``protein.alongside``).
    sensing : μ_i per bead (scalar or (p,)): partial information (Ch. 3). Every bead i then has
        its own potential over the beads whose order lies between the lowest and highest it
        senses; the step follows Σ_i −∇ log φ̂_i (each robot's own descent direction; summing the
        gradients of φ̌_i themselves is not representable: their factors (φ̌_i/k)(1 − σ_i)
        underflow). None: complete information, the protein path.
    noise_std : Gaussian noise (radians) on every angle reading, drawn each step (eq. 3.15); the
        collision guard is then off and the overlaps that start are counted (``collisions``).
    contact_tier : :class:`ContactTier`, optional: the attraction is γ + its term instead of γ
        alone (the recorded ``gamma`` series is then that sum). Complete information only.
    angle_weights : ndarray (2p − 5,), positive, optional: γ = Σ c_i (w − w_g)_i² with these
        c_i (deg²), so angles with larger weights are pulled harder towards their goal.
    control : :class:`RunControl`, optional: lets another thread read the run's work so far and
        end it early (status "cancelled").
    """
    args = chain_inputs(start, goal, lengths, radii, contacts=contacts, cutoff=cutoff,
                        beta_separation=beta_separation, wrap_phi=wrap_phi, rule=rule, escape=escape,
                        frame_stride=frame_stride, start_pose=start_pose, goal_pose=goal_pose,
                        pose_rate=pose_rate, parallel=parallel, sensing=sensing,
                        noise_std=noise_std, contact_tier=contact_tier,
                        angle_weights=angle_weights, control=control)
    status, steps, nf, n_esc, work, final_gamma = _driver.drive_chain(*args)
    sen, rec = args[-2], args[-1]
    return _chain_run(rec, sen, status, steps, nf, n_esc, work, final_gamma)


class RunControl:
    """A handle on kernel runs going on in another thread: how much work they have done, and a
    way to end them early.

    Pass one to :func:`run_chain` (``control=``); every run it is given starts from a fresh
    driver state, which the kernel updates in place, so :attr:`work` can be read while the run
    goes on. :meth:`stop` ends the current run at its next step (status ``"cancelled"``) and
    every later one at its first. A run's path up to its end does not depend on either.
    """

    def __init__(self):
        self.stopped = False
        self.threads = 0
        self._state = np.zeros(1, dtype=R.DRIVER_STATE)

    def fresh_state(self) -> np.ndarray:
        """A zeroed driver state for the next run (already stopped if :meth:`stop` was called)."""
        state = np.zeros(1, dtype=R.DRIVER_STATE)
        state[0]["stop"] = int(self.stopped)
        state[0]["threads"] = self.threads
        self._state = state
        return state

    def set_threads(self, n: int) -> None:
        """Threads of the parallel pair loop from the next step on (this run and later ones);
        the path is bitwise the same for any count. The count stays set in the thread that ran
        the kernel (numba's thread count is per thread)."""
        self.threads = int(n)
        self._state[0]["threads"] = self.threads

    @property
    def work(self) -> int:
        """Work steps of the current (or last) run so far."""
        return int(self._state[0]["work"])

    def stop(self) -> None:
        self.stopped = True
        self._state[0]["stop"] = 1


def chain_inputs(start, goal, lengths, radii, *, contacts, cutoff, beta_separation, wrap_phi,
                 rule, escape, frame_stride, start_pose, goal_pose, pose_rate, parallel, sensing,
                 noise_std, contact_tier=None, angle_weights=None, control=None) -> tuple:
    """:func:`run_chain`'s arguments checked and packed as ``_driver.drive_chain`` takes them:
    (start, goal, Geometry, Stepping, Motion, Escapes, Tracking, Sensing, Records)."""
    # fresh writeable copies: numba compiles read-only arrays as another type
    start = np.array(start, dtype=float, order="C")
    goal = np.array(goal, dtype=float, order="C")
    lengths = np.array(lengths, dtype=float, order="C")
    radii = np.array(radii, dtype=float, order="C")
    p = lengths.shape[0] + 1
    n = 2 * p - 5
    if p < 5:
        raise ValueError(f"a chain needs at least 5 beads, got {p}")
    if start.shape != (n,) or goal.shape != (n,):
        raise ValueError(f"start and goal must have 2p−5 = {n} angles")
    if not (np.all(np.isfinite(start)) and np.all(np.isfinite(goal))):
        raise ValueError("start and goal angles must be finite")
    if contacts is None:
        contacts = np.zeros((0, 2), dtype=np.int64)
    contacts = np.ascontiguousarray(contacts, dtype=np.int64).reshape(-1, 2)
    frame_stride = max(1, int(frame_stride))
    max_steps = int(rule.max_steps)
    n_frames_max = max_steps // frame_stride + 2
    rec = R.Records(
        series=np.full((max_steps + 1, len(SERIES_COLUMNS)), np.nan),
        frames=np.empty((n_frames_max, n)), frame_steps=np.empty(n_frames_max, dtype=np.int64),
        frame_pose=np.empty((n_frames_max, 6)),
        first_step=np.full(contacts.shape[0], -1, dtype=np.int64),
        esc_rec=np.full((max(1, int(escape.max_escapes)), R.N_ESCAPE_COLUMNS), np.nan),
        angle_path=np.zeros(n), counts=np.zeros(1, dtype=np.int64),
        state=np.zeros(1, dtype=R.DRIVER_STATE) if control is None else control.fresh_state())
    pose0 = np.zeros(6) if start_pose is None else np.asarray(start_pose, float)
    poseg = pose0.copy() if goal_pose is None else np.asarray(goal_pose, float)
    trk = R.Tracking(contacts[:, 0].copy(), contacts[:, 1].copy(), float(cutoff), frame_stride,
                     np.ascontiguousarray(pose0), np.ascontiguousarray(poseg), float(pose_rate))
    sen = _sensing(p, int(beta_separation), parallel, sensing, noise_std)
    # continuous motion: the barrier keeps pairs a sub-step further apart than the guarantee
    # needs, so a pair at the barrier can still slide past in whole sub-steps (no crawl)
    margin = 0.5 * rule.barrier_margin if noise_std == 0 else 0.0
    complete = sensing is None and noise_std == 0
    geo = R.Geometry(lengths, radii + margin, p - 2, int(beta_separation), bool(wrap_phi),
                     _angle_weights(angle_weights, n, complete),
                     *_contact_arrays(contact_tier, p, complete))
    stp = R.Stepping(RULES[rule.rule], math.radians(rule.step_deg), float(rule.near_goal),
                     float(rule.dt), float(rule.gamma_tol), max_steps, int(rule.max_halvings),
                     float(rule.reach), float(rule.rmsd_tol))
    mot = R.Motion(float(rule.bead_cap), float(rule.sub_step), float(rule.lever_power), margin,
                   int(rule.slide_after))
    esc = R.Escapes(int(escape.stall_window), float(escape.stall_fraction), ESCAPES[escape.strategy],
                    int(escape.max_escapes), int(escape.walk_steps), math.radians(escape.walk_step_deg),
                    int(escape.n_flip), int(escape.seed) % (2**32), int(escape.crawl_windows),
                    np.array([ESCAPES[a] for a in escape.auto_order], dtype=float),
                    int(escape.max_work))
    return start, goal, geo, stp, mot, esc, trk, sen, rec


def _angle_weights(weights, n: int, complete: bool) -> np.ndarray:
    """Geometry's per-angle weights in γ: empty (all 1) when not given."""
    if weights is None:
        return np.zeros(0)
    weights = np.array(weights, dtype=float).reshape(-1)
    if not complete:
        raise ValueError("angle weights need complete information without noise")
    if weights.shape != (n,) or not (np.all(np.isfinite(weights)) and np.all(weights > 0)):
        raise ValueError(f"angle weights must be {n} positive numbers")
    return weights


def _contact_arrays(tier: ContactTier | None, p: int, complete: bool) -> tuple:
    """(go_i, go_j, go_d0, go_eps, go_scale, go_range) of Geometry: empty with scale 0 without a
    tier."""
    if tier is None:
        z = np.zeros(0)
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), z, z.copy(), 0.0, 0.0
    if not complete:
        raise ValueError("a contact tier needs complete information without noise")
    pairs = np.ascontiguousarray(tier.pairs, dtype=np.int64).reshape(-1, 2)
    if pairs.size and (pairs.min() < 0 or pairs.max() >= p):
        raise ValueError(f"contact tier pairs must index the {p} beads")
    return (pairs[:, 0].copy(), pairs[:, 1].copy(),
            np.array(tier.distances, dtype=float), np.array(tier.weights, dtype=float),
            float(tier.scale), float(tier.range))


def straight_join(w_from, w_to, lengths, radius, beta_separation, bead_cap, sub_step,
                  max_angle_deg=1.0):
    """Straight torsion-space steps from ``w_from`` to ``w_to`` under the continuous rule's
    guarantee, or None where it cannot be given.

    The segment is cut into equal steps, each moving no bead more than ``bead_cap`` (superposed)
    and no angle more than ``max_angle_deg`` (the step rule's own cap, so that a step stays short
    along the way as well as between its ends), and each step is certified by the kernel's swept
    guard (``_motion.swept_clearance``, sub-steps of at most ``sub_step`` Å) for radius ρ and
    pairs at least ``beta_separation`` apart. Returns (steps, rows): the torsions after each step
    (n, 2p − 5), the last one ``w_to`` itself, and per step (largest move Å, certified clearance
    beyond 2ρ Å).
    """
    w_from = np.array(w_from, dtype=float)
    w_to = np.array(w_to, dtype=float)
    lengths = np.ascontiguousarray(lengths, dtype=float)
    dw = w_to - w_from
    p, n = lengths.shape[0] + 1, w_from.shape[0]
    nt = p - 2
    if not np.any(dw):
        return np.empty((0, n)), np.empty((0, 2))
    xa, xb = np.empty((p, 3)), np.empty((p, 3))
    nerf(lengths, w_from[:nt], w_from[nt:], xa)
    nerf(lengths, w_to[:nt], w_to[nt:], xb)
    n_steps = max(1, math.ceil(superposed_max_move(xb, xa) / bead_cap),
                  math.ceil(np.abs(dw).max() / math.radians(max_angle_deg)))
    n_close = min(p * (p - 1) // 2, R.PAIRS_PER_BEAD * p)  # as the driver's workspace
    work = (np.empty(n), np.empty((MAX_SUBSTEPS + 1, p, 3)), np.empty(MAX_SUBSTEPS),
            np.empty((n_close, 2), dtype=np.int64), np.empty(n_close))
    chain = Sweep(lengths, nt, np.full(p, float(radius)), beta_separation)
    steps, rows = np.empty((n_steps, n)), np.empty((n_steps, 2))
    w, x0, x1 = w_from, xa, np.empty((p, 3))
    for s in range(1, n_steps + 1):
        nxt = w_to if s == n_steps else w_from + dw * (s / n_steps)
        nerf(lengths, nxt[:nt], nxt[nt:], x1)
        move = superposed_max_move(x1, x0)
        clear, _, _ = swept_clearance(w, nxt - w, chain, x0, x1, sub_step, 0.0, move, work)
        if not (clear > 0.0 and move <= bead_cap * (1 + 1e-9)):
            return None
        steps[s - 1], rows[s - 1] = nxt, (move, clear)
        w, x0, x1 = nxt, x1, x0
    return steps, rows


def _sensing(p: int, min_sep: int, parallel, sensing, noise_std: float) -> R.Sensing:
    """The pair-loop mode (serial below PARALLEL_FROM beads unless told) and partial info."""
    if parallel is None:
        mode = R.PAIRS_BLOCKED if p >= PARALLEL_FROM else R.PAIRS_SERIAL
    else:
        mode = R.PAIRS_PARALLEL if parallel else R.PAIRS_BLOCKED
    bounds = _pairs.block_bounds(p, min_sep) if mode else np.zeros(1, dtype=np.int64)
    mu = np.full(p, np.inf) if sensing is None else np.broadcast_to(np.asarray(sensing, float), (p,)).copy()
    return R.Sensing(mode, bounds, sensing is not None, mu, float(noise_std), np.ones(p))


def _chain_run(rec, sen, status, steps, nf, n_esc, work, final_gamma) -> "ChainRun":
    names = {v: k for k, v in ESCAPES.items()}
    escapes = [
        dict(
            step=int(r[R.ER_STEP]), strategy=names[int(r[R.ER_STRATEGY])],
            gamma_before=float(r[R.ER_GAMMA_BEFORE]), gamma_after=float(r[R.ER_GAMMA_AFTER]),
            accepted=bool(r[R.ER_ACCEPTED] > 0.5), work_steps=int(r[R.ER_WORK]),
        )
        for r in rec.esc_rec[:n_esc]
    ]
    rows = rec.series[: steps + 1]
    return ChainRun(
        status=STATUS[int(status)],
        steps=int(steps),
        work_steps=int(work),
        final_gamma=float(final_gamma),
        series={name: rows[:, i].copy() for i, name in enumerate(SERIES_COLUMNS)},
        # a view, not a copy: the kernel's frame buffer is the run's largest array, and a copy
        # held both at once (rows past nf never written take no memory)
        frames=rec.frames[:nf],
        frame_steps=rec.frame_steps[:nf].copy(),
        poses=rec.frame_pose[:nf].copy(),
        first_step=rec.first_step,
        escapes=escapes,
        angle_path=rec.angle_path,
        collisions=int(rec.counts[0]),
        robot_k=sen.k_rob,
    )


FREE_SERIES = ("gamma", "min_gap", "min_boundary_gap", "max_goal_distance", "collisions", "mean_n")


@dataclass
class FreeRun:
    """A run of free spherical bodies. series: dict of arrays (steps + 1,) — gamma (Σ|b − g|²),
    min_gap (smallest surface gap between bodies), min_boundary_gap, max_goal_distance,
    collisions (so far), mean_n; frames (F, p, 3) at frame_steps; path_length (p,)."""

    status: str
    steps: int
    collisions: int
    series: dict
    frames: np.ndarray
    frame_steps: np.ndarray
    path_length: np.ndarray

    @property
    def final(self) -> np.ndarray:
        return self.frames[-1]


REAL_TYPES = (int, float, np.integer, np.floating)  # what a real-valued argument may be


def is_real(v) -> bool:
    """A finite real argument (Python's or numpy's number)."""
    return isinstance(v, REAL_TYPES) and math.isfinite(v)


def is_whole(v) -> bool:
    """An integer argument (Python's or numpy's), not a bool and not a float."""
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def _check_free_inputs(radii, mu, workspace_radius, noise_std, n0, step, near_goal, tol,
                       max_steps, max_halvings, dt) -> None:
    """ValueError for an input the free-body kernel cannot take: its records are sized by
    max_steps (a negative one would write outside them), and a NaN or negative length or noise
    level would run to a meaningless status."""
    checks = [
        (bool(np.all(np.isfinite(radii)) and np.all(radii >= 0)), "radii must be finite and ≥ 0"),
        (not np.any(np.isnan(mu)) and bool(np.all(mu >= 0)), "sensing must be ≥ 0 (inf: unlimited)"),
        (math.isfinite(workspace_radius) and workspace_radius > 0,
         "workspace_radius must be finite and > 0"),
        (math.isfinite(noise_std) and noise_std >= 0, "noise_std must be finite and ≥ 0"),
        (math.isfinite(n0) and n0 > 0, "n0 must be finite and > 0"),
        (math.isfinite(step) and step > 0 and math.isfinite(near_goal) and near_goal > 0,
         "step and near_goal must be finite and > 0"),
        (math.isfinite(tol) and tol > 0, "tol must be finite and > 0"),
        (is_whole(max_steps) and 0 <= max_steps <= 10**8, "max_steps must be a whole number in 0…1e8"),
        (is_whole(max_halvings) and max_halvings >= 0, "max_halvings must be a whole number ≥ 0"),
        (math.isfinite(dt), "dt must be finite"),
    ]
    for ok, message in checks:
        if not ok:
            raise ValueError(message)


def run_free_bodies(
    start: np.ndarray,
    goals: np.ndarray,
    radii: np.ndarray,
    workspace_radius: float,
    *,
    sensing: np.ndarray | float = np.inf,
    noise_std: float = 0.0,
    guard: bool | None = None,
    n0: float = 1.0,
    adapt: bool = True,
    step: float = 0.25,
    near_goal: float = 0.2,
    tol: float | None = None,
    max_steps: int = 5000,
    max_halvings: int = 30,
    frame_stride: int = 1,
    seed: int = 0,
    gamma: str = "semi-cooperative",
    noise_on: str = "others",
    dt: float = 0.0,
) -> FreeRun:
    """Independent bodies in a spherical workspace on their own APFs (thesis Ch. 2).

    start, goals : (p, 3); radii : (p,); sensing : μ_i, scalar or (p,); noise_std : std of the
    Gaussian noise on position readings (eq. 2.9); guard : refuse overlapping steps (default: on
    without noise, off with it — noisy robots act on their readings and may collide); tol :
    convergence when every body is within tol of its goal (default 1 % of the workspace radius).
    gamma : "semi-cooperative" (γ_i sums the goal distances of i and every body it senses) or
    "own" (i's alone); noise_on : "others" (a body reads its own position exactly) or "all";
    dt : 0 for the normalized step (largest coordinate change min(step, near_goal·√γ_i)), > 0
    for first-order dynamics ḃ = −∇ log φ̂ with a fixed time step dt under the same cap.
    Units are the caller's (lengths consistent with radii and workspace_radius).
    """
    start = np.array(start, dtype=float, order="C")
    goals = np.array(goals, dtype=float, order="C")
    radii = np.array(radii, dtype=float, order="C")
    p = start.shape[0]
    if start.shape != (p, 3) or goals.shape != (p, 3) or radii.shape != (p,):
        raise ValueError("start and goals must be (p, 3) and radii (p,)")
    if not (np.isfinite(start).all() and np.isfinite(goals).all()):
        raise ValueError("positions must be finite")
    mu = np.broadcast_to(np.asarray(sensing, dtype=float), (p,)).copy()
    guard = (noise_std == 0) if guard is None else bool(guard)
    tol = 0.01 * workspace_radius if tol is None else float(tol)
    _check_free_inputs(radii, mu, workspace_radius, noise_std, n0, step, near_goal, tol,
                       max_steps, max_halvings, dt)
    nf = max_steps // max(1, frame_stride) + 2
    rec = _free.FreeRecords(np.full((max_steps + 1, len(FREE_SERIES)), np.nan),
                            np.empty((nf, p, 3)), np.empty(nf, dtype=np.int64), np.zeros(p))
    if gamma not in ("semi-cooperative", "own") or noise_on not in ("others", "all") or not dt >= 0:
        raise ValueError("gamma must be semi-cooperative or own, noise_on others or all, dt ≥ 0")
    opts = np.zeros(_free.FREE_N_OPTS)
    opts[_free.FREE_STEP_CAP], opts[_free.FREE_NEAR_GOAL], opts[_free.FREE_TOL] = step, near_goal, tol
    opts[_free.FREE_MAX_HALVINGS], opts[_free.FREE_ADAPT] = max_halvings, float(bool(adapt))
    opts[_free.FREE_NOISE_OWN] = float(noise_on == "all")
    opts[_free.FREE_OWN_GAMMA] = float(gamma == "own")
    opts[_free.FREE_FIXED_DT] = dt
    world = _free.FreeWorld(radii, float(workspace_radius), mu)
    schedule = _free.FreeSchedule(float(noise_std), guard, int(max_steps),
                                  max(1, int(frame_stride)), int(seed) % (2**32))
    status, steps, n_frames, collisions = _free.drive_free(
        start, goals, world, np.full(p, float(n0)), opts, schedule, rec)
    rows = rec.series[: steps + 1]
    return FreeRun(STATUS[int(status)], int(steps), int(collisions),
                   {k: rows[:, i].copy() for i, k in enumerate(FREE_SERIES)},
                   rec.frames[:n_frames].copy(), rec.frame_steps[:n_frames].copy(), rec.path_len)


def tiny_chain(p: int = 8) -> tuple:
    """(start, goal, lengths) of a chain of ``p`` beads: the inputs the warm-ups compile on."""
    lengths = np.full(p - 1, 3.8)
    start = np.concatenate([np.full(p - 2, math.radians(170)), np.full(p - 3, math.pi)])
    goal = np.concatenate([np.full(p - 2, math.radians(100)), np.full(p - 3, 1.0)])
    return start, goal, lengths


def tiny_driver_inputs(parallel=None, tier=False, sensing=None, noise_std=0.0) -> tuple:
    """``chain_inputs`` of a tiny run of three steps (``tiny_chain``), the inputs the driver's
    specializations are compiled on: the pair loop's blocks (``parallel``), the contact tier,
    the robots' partial information (``sensing``) and noisy readings."""
    start, goal, lengths = tiny_chain()
    pair = np.array([[0, 4]])
    tier = ContactTier(pair, np.array([6.0]), np.array([1.0]), 1.0) if tier else None
    return chain_inputs(start, goal, lengths, np.full(len(lengths) + 1, 1.5), contacts=pair,
                        cutoff=7.0, beta_separation=2, wrap_phi=False,
                        rule=StepRule(max_steps=3, bead_cap=1.0),
                        escape=EscapePolicy(strategy="none"), frame_stride=1, start_pose=None,
                        goal_pose=None, pose_rate=0.05, parallel=parallel, sensing=sensing,
                        noise_std=noise_std, contact_tier=tier)


def _compile_chain_driver(**kw) -> None:
    """Compile (or load) the driver for ``tiny_driver_inputs(**kw)``: on a second core as well
    when it is cold (``_split``)."""
    args = tiny_driver_inputs(**kw)
    callees = [getattr(_driver, name) for name in _driver.HALF]
    with _split.second_core(_driver._drive, _driver.drive_args(*args), callees,
                            ["-m", "foldpath.core._half", json.dumps(kw)]):
        _driver.drive_chain(*args)


def compile_drivers(plain_only: bool = False, blocks: bool = True, serial: bool = True,
                    tier: bool = True, free: bool = True) -> None:
    """Compile (or load from the cache) every specialization of the chain driver and of the free
    bodies' kernels, on tiny inputs: the plain chain run (with ``serial``, the pair loop of
    chains under PARALLEL_FROM beads; with ``blocks``, its blocks, of longer chains) and, unless
    ``plain_only``, the contact tier's (``tier``), the robots' partial information and noisy
    readings, and the free bodies (``free``: :func:`compile_free_bodies`).

    numba numbers a kernel's cached specializations in the order one process compiled them, so
    worker processes that compile different specializations at once in an empty cache write
    their entries under the same numbers and a later load runs another specialization's code
    (a crash). Whoever starts worker processes calls this first (``executor.run_indexed``, unless
    its caller names what the workers compile, its ``warm``); with a filled cache it only loads
    (well under a second)."""
    if serial or not plain_only:
        _compile_chain_driver()
    if blocks:
        _compile_chain_driver(parallel=True)
    if plain_only:
        return
    if tier:
        _compile_chain_driver(tier=True)
    _compile_chain_driver(sensing=10.0)
    _compile_chain_driver(noise_std=0.1)
    if free:
        compile_free_bodies()


def compile_free_bodies() -> None:
    """Compile (or load) the free bodies' kernels: plain, with noisy readings, with partial
    sensing and with each body's own γ (the robots' independent scenarios)."""
    x0 = np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]])
    for kw in ({}, {"noise_std": 0.1}, {"sensing": 3.0}, {"gamma": "own"}):
        run_free_bodies(x0, x0[::-1].copy() + 1.0, np.full(2, 0.5), 20.0, max_steps=3, **kw)
