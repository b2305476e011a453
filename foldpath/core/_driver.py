"""The chain driver: the whole run of a chain on the torsion APF (eqs. 3.11-3.13) in one call.

The loop is cut into named pieces that share one state record (``_records.DRIVER_STATE``) and a
workspace of arrays: record the state, test for a stall and judge or begin an escape, choose a
direction, shape it by the step rule, take the guarded step, accept it. Parameters come as the
named tuples of ``_records``.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np

from ._jit import copy1, copy2, given, heap_record, inner, jit, keyed, piece, set_threads
from ._apf import (adapted_k, blended_gradient, contact_term, gamma_deg2, goal_offsets,
                   log_phi_hat, log_potential_gradient, phi_check, weighted_gamma_deg2)
from ._kinematics import angle_gradient, nerf
from ._pairs import (count_new_overlaps, near_least, near_pairs, near_sublist, pair_term,
                     pair_term_serial)
from ._partial import Robots, partial_direction, sensed_ranges
from ._steps import _max_abs, clamp_theta, shape_step
from ._motion import (MAX_SUBSTEPS, Sweep, cap_bead_move, lever_norms, slide_step_listed,
                      superposed_max_move, superposed_rmsd, swept_clearance_listed)
from ._escapes import begin_strategy, escape_accepted, walk_blocked, walk_leg
from ._records import Geometry, Records
from ._records import (CANCELLED, CONVERGED, CRAWL, ESCAPE_AUTO, ESCAPE_NONE, MAX_STEPS,
                       MAX_WORK, NUMERICAL, PAIRS_SERIAL, PROGRESS, NEAR_SKIN, SLIDE_GAP, STALL,
                       STALLED, STUCK)
from ._records import (CRAWL_FRACTION, CRAWL_LIMITED, ER_ACCEPTED, ER_GAMMA_AFTER,
                       ER_GAMMA_BEFORE, ER_STEP, ER_STRATEGY, ER_WORK, FULL_CAP_SHARE,
                       PAIRS_PER_BEAD, SER_CLEARANCE, SER_GAMMA, SER_HALVINGS, SER_K,
                       SER_LOG_BETA, SER_LOG_PHI_HAT, SER_MOVE, SER_PHI_CHECK, SER_Q,
                       THETA_MARGIN)

# the arrays one run works in (allocated once per run, inside the kernel): a heap record, so the
# kernels pass it by reference
WorkType, Work, _ = heap_record("Work", tuple(
    "w goal trial diff grad_S grad step local forces t_local t_forces pose flips walk_dir caps "
    "levers dwt best_g pw mwork s_w s_goal s_first s_pose push step0 kept near native x_near "
    "tight go_forces go_grad ft".split()), __name__)
# what a run uses beyond a protein fold, known when the driver is compiled: True, or None when
# the run does not use it (then its code is not compiled: ``_jit.given``). robots: partial
# information or noisy readings (Ch. 3); go: the contact tier
Features = namedtuple("Features", "robots go blocks")
# partial information and noisy readings (robot chains, Ch. 3)
ReadingsType, Readings, _ = heap_record(
    "Readings", ("lo", "hi", "cnt", "Cw", "Qs", "read_w", "read_x", "read_f", "read_d", "over"),
    __name__)
# the run's chain and its outputs as the driver's pieces take them: the same fields as the
# caller's named tuples (_records.Geometry, _records.Records), held by reference
GeometryRefType, GeometryRef, geometry_ref = heap_record("GeometryRef", Geometry._fields,
                                                         __name__)
RecordsRefType, RecordsRef, records_ref = heap_record("RecordsRef", Records._fields, __name__)

NEAR_UNKNOWN = 0  # what the near list says of a trial (_near_verdict)
NEAR_OVERLAP = 1
NEAR_CLEAR = 2

GO_ON = 0  # what the stall test tells the loop
NEXT = 1
STOP = 2

# the pair term of the run's mode; with Features.blocks None (PAIRS_SERIAL) only the plain loop
_pair_term_if = keyed(pair_term, pair_term_serial)


@inner
def _chain_state(w, geo, local, forces, pw):
    """Rebuild the C-alphas from ``w``; (log β, least pair excess) and the pair forces."""
    n_theta = geo.n_theta
    n_phi = w.shape[0] - n_theta
    nerf(geo.lengths, w[:n_theta], w[n_theta : n_theta + n_phi], local)
    mode, bounds, bufs, totals, leasts, blocks = pw
    return _pair_term_if(blocks, mode, local, geo.radii, geo.min_sep, forces, bounds, bufs,
                         totals, leasts)


@inner
def _track_contacts(x, ci, cj, cutoff2, step, first_step):
    """Q, the fraction of tracked pairs within the cutoff; first formation steps updated."""
    formed = 0
    for c in range(ci.shape[0]):
        a = ci[c]
        b = cj[c]
        d0 = x[a, 0] - x[b, 0]
        d1 = x[a, 1] - x[b, 1]
        d2 = x[a, 2] - x[b, 2]
        if d0 * d0 + d1 * d1 + d2 * d2 < cutoff2:
            formed += 1
            if first_step[c] < 0:
                first_step[c] = step
    if ci.shape[0] == 0:
        return 0.0
    return formed / ci.shape[0]


@inner
def _attraction(wk, geo):
    """The attractive tier at the current state (wk.w, its beads in wk.local): γ (deg², with the
    per-angle weights when given), plus go_scale · G of the contact tier when it is on (its bead
    gradient left in wk.go_forces)."""
    goal_offsets(wk.w, wk.goal, geo.n_theta, geo.wrap_phi, wk.diff)
    a = weighted_gamma_deg2(wk.diff, geo.angle_weight)
    if geo.go_scale > 0.0:
        a += _contact_if(wk.ft.go, wk, geo)
    return a


@inner
def _contact(wk, geo):
    """go_scale · G, the contact tier at the current state; its bead gradient in wk.go_forces."""
    return geo.go_scale * contact_term(wk.local, geo.go_i, geo.go_j, geo.go_d0, geo.go_eps,
                                       geo.go_range, wk.go_forces)


_contact_if = given(_contact, 0.0)


@inner
def _restore(w, goal, first_step, pose, s_w, s_goal, s_first, s_pose):
    """Roll the state back to the snapshot taken at a stall."""
    copy1(w, s_w)
    copy1(goal, s_goal)
    copy1(first_step, s_first)
    copy1(pose, s_pose)


@jit
def _stall_verdict(series, best_g, s, window, fraction, bead_cap):
    """Why γ did or did not fall over the last ``window`` steps (series rows s − window … s).

    PROGRESS: γ fell by at least ``fraction``, or the chain is travelling: every step of the
    window moved a bead by the full bead cap, none was halved, and log φ̂ fell at every one (a
    long or kinked chain far from its goal can lower γ by far less than ``fraction`` per window
    at the cap's speed, and its γ may even rise while the potential it descends falls). CRAWL: γ
    did not fall enough, but most of those steps were limited (the collision guard halved them, or
    they moved a bead by the full bead cap) and the lowest γ so far still crept down (by ≥
    fraction/20): the chain is being steered past an obstacle. STALL: γ flat with free steps (a
    minimum or a cycle).
    """
    then = max(s - window, 0)
    if series[s, SER_GAMMA] <= (1.0 - fraction) * series[then, SER_GAMMA]:
        return PROGRESS
    if bead_cap > 0.0 and _travelling(series, s, window, bead_cap):
        return PROGRESS
    if best_g[s] < (1.0 - CRAWL_FRACTION * fraction) * best_g[then] and \
            _limited_share(series, s, window, bead_cap) > CRAWL_LIMITED:
        return CRAWL
    return STALL


@jit
def _travelling(series, s, window, bead_cap):
    """Every step of the last ``window`` moved the full bead cap, unhalved, down log φ̂."""
    if s < window:
        return False
    for q in range(s - window + 1, s + 1):
        if series[q, SER_HALVINGS] > 0.0 or not series[q, SER_MOVE] >= FULL_CAP_SHARE * bead_cap or \
                not series[q, SER_LOG_PHI_HAT] < series[q - 1, SER_LOG_PHI_HAT]:
            return False
    return True


@jit
def _limited_share(series, s, window, bead_cap):
    """Share of the last ``window`` steps that the guard halved or the bead cap held back."""
    n = 0
    for q in range(max(s - window + 1, 1), s + 1):
        if series[q, SER_HALVINGS] > 0.0 or \
                (bead_cap > 0.0 and series[q, SER_MOVE] >= FULL_CAP_SHARE * bead_cap):
            n += 1
    return n / window


@piece
def _store_frame(st, rec, w, pose):
    copy1(rec.frames[st.n_frames], w)
    rec.frame_steps[st.n_frames] = st.s
    copy1(rec.frame_pose[st.n_frames], pose)
    st.n_frames += 1


@piece
def _record(st, rec, wk, track, lph, pc, q_now):
    """Row s of the series (the state after s accepted steps), and a frame every stride."""
    s = st.s
    series = rec.series
    series[s, SER_GAMMA] = st.gamma
    series[s, SER_LOG_BETA] = st.S
    series[s, SER_LOG_PHI_HAT] = lph
    series[s, SER_PHI_CHECK] = pc
    series[s, SER_K] = st.k
    series[s, SER_Q] = q_now
    series[s, SER_HALVINGS] = st.halvings
    wk.best_g[s] = st.gamma if s == 0 else min(st.gamma, wk.best_g[s - 1])
    if s % track.frame_stride == 0 and (st.n_frames == 0 or rec.frame_steps[st.n_frames - 1] != s):
        _store_frame(st, rec, wk.w, wk.pose)


@inner
def _judge_escape(st, rec, wk, geo, esc):
    """The pending escape has reached its next stall: keep it if that lies lower than the stall
    it left, else roll back to that stall. Returns True when the rolled-back path should descend
    for a window before the next attempt."""
    p_i = st.pending
    rec.esc_rec[p_i, ER_GAMMA_AFTER] = st.gamma
    rec.esc_rec[p_i, ER_WORK] = st.work - rec.esc_rec[p_i, ER_WORK]
    st.pending = -1
    if st.gamma < st.snap_gamma:
        rec.esc_rec[p_i, ER_ACCEPTED] = 1.0
        st.tries_here = 0
        return False
    rec.esc_rec[p_i, ER_ACCEPTED] = 0.0
    _roll_back(st, rec, wk, geo)
    st.k = st.snap_k
    if st.n_esc < esc.max_escapes:
        st.window_start = st.s
        st.crawl_left = esc.crawl_windows
        return True
    return False


@inner
def _roll_back(st, rec, wk, geo):
    """Back to the stall the pending attempt left (its beads, pair term and attraction); the
    attempt's frames are cut off the path."""
    _restore(wk.w, wk.goal, rec.first_step, wk.pose, wk.s_w, wk.s_goal, wk.s_first, wk.s_pose)
    st.S, st.least = _chain_state(wk.w, geo, wk.local, wk.forces, wk.pw)
    st.gamma = _attraction(wk, geo)
    st.s = st.snap_step
    st.n_frames = st.snap_frames
    st.near_eff = np.nan
    st.near_drift = np.inf


@inner
def _begin_escape(st, rec, wk, geo, esc):
    """Snapshot the state at this stall and start the next escape (method §9)."""
    copy1(wk.s_w, wk.w)
    copy1(wk.s_goal, wk.goal)
    copy1(wk.s_first, rec.first_step)
    copy1(wk.s_pose, wk.pose)
    st.snap_k = st.k
    st.snap_step = st.s
    st.snap_frames = st.n_frames
    st.snap_gamma = st.gamma
    strategy = esc.strategy
    if strategy == ESCAPE_AUTO:  # what has not yet failed at this stall
        strategy = int(esc.auto_order[st.tries_here % esc.auto_order.shape[0]])
    st.tries_here += 1
    r = rec.esc_rec[st.n_esc]
    r[ER_STEP] = st.s
    r[ER_STRATEGY] = strategy
    r[ER_GAMMA_BEFORE] = st.gamma
    r[ER_GAMMA_AFTER] = np.nan
    r[ER_ACCEPTED] = 0.0
    r[ER_WORK] = st.work  # the work it spends: taken off at its end
    st.pending = st.n_esc
    st.n_esc += 1
    begin_strategy(strategy, st, wk, geo, esc)  # what it changes: _escapes
    st.window_start = st.s


@piece
def _window_ends(st, esc):
    return st.walk_left == 0 and (st.blocked != 0 or st.s - st.window_start >= esc.stall_window)


@inner
def _stall_test(st, rec, wk, geo, esc, cont, bead_cap):
    """At the end of a window (or when blocked; ``_window_ends``): progress, a crawl, or a
    stall, and at a stall the escape bookkeeping. Returns GO_ON (take a step), NEXT (loop again)
    or STOP."""
    if st.blocked != 0:
        verdict = STALL
    else:
        verdict = _stall_verdict(rec.series, wk.best_g, st.s, esc.stall_window,
                                 esc.stall_fraction, bead_cap if cont else 0.0)
    crawling = verdict == CRAWL and st.crawl_left > 0
    if crawling:
        # collision-limited crawl, not a minimum: the guard is steering the chain past an
        # obstacle; give the plain descent more windows before calling it a stall
        st.crawl_left -= 1
        st.window_start = st.s
    elif verdict == PROGRESS:
        st.crawl_left = esc.crawl_windows
    st.blocked = 0
    if verdict == PROGRESS or crawling:
        return GO_ON
    if st.pending >= 0 and _judge_escape(st, rec, wk, geo, esc):
        return NEXT  # let the plain descent go on from the stall for a window first
    if esc.strategy == ESCAPE_NONE or st.n_esc >= esc.max_escapes:
        st.status = STALLED
        return STOP
    _begin_escape(st, rec, wk, geo, esc)
    return NEXT


@inner
def _read_direction(st, wk, rd, geo, stp, sen):
    """Robots read the angles (eq. 3.15: with Gaussian noise) and act on the reading: Σ of every
    robot's own descent direction over what it senses; returns the step cap."""
    n = wk.w.shape[0]
    n_theta = geo.n_theta
    p = geo.lengths.shape[0] + 1
    read_w, w = rd.read_w, wk.w
    for i in range(n):
        read_w[i] = w[i] + (sen.noise_std * np.random.standard_normal() if sen.noise_std > 0.0 else 0.0)
    clamp_theta(rd.read_w, n_theta, THETA_MARGIN, math.pi - THETA_MARGIN)
    nerf(geo.lengths, rd.read_w[:n_theta], rd.read_w[n_theta:], rd.read_x)
    goal_offsets(rd.read_w, wk.goal, n_theta, geo.wrap_phi, rd.read_d)
    if sen.partial:
        sensed_ranges(rd.read_x, sen.mu, rd.lo, rd.hi)
    else:
        lo, hi = rd.lo, rd.hi
        for i in range(p):
            lo[i] = 0
            hi[i] = p - 1
    _, _, st.k = partial_direction(rd.read_x, rd.read_d, n_theta, geo.radii, geo.min_sep,
                                   Robots(rd.lo, rd.hi, sen.k_rob), stp.gamma_tol, True,
                                   (rd.read_f, wk.grad_S, rd.cnt, rd.Cw, rd.Qs), wk.grad)
    return min(stp.step_cap, stp.near_goal * math.sqrt(st.gamma) * (math.pi / 180.0))


_read_direction_if = given(_read_direction, 0.0)


@inner
def _new_overlaps(local, geo, rd):
    """Pairs that overlap now and did not at the last step (noisy robots, no guard)."""
    return count_new_overlaps(local, geo.radii, geo.min_sep, rd.over)


_new_overlaps_if = given(_new_overlaps, 0)


@piece
def _direction(st, wk, rd, geo, stp, sen, esc, mot):
    """The descent direction in wk.grad (a random-walk leg, the robots' readings, or −∇ log φ̂
    of the APF) and the step cap (radians)."""
    grad = wk.grad
    n = grad.shape[0]
    if st.walk_left > 0:
        return walk_leg(wk, esc)
    if sen.partial or sen.noise_std > 0.0:
        return _read_direction_if(wk.ft.robots, st, wk, rd, geo, stp, sen)
    angle_gradient(wk.local, wk.forces, geo.n_theta, wk.grad_S)
    if geo.go_scale > 0.0 or geo.angle_weight.shape[0] > 0:
        if geo.go_scale > 0.0:  # wk.go_forces is the current state's (_attraction)
            angle_gradient(wk.local, wk.go_forces, geo.n_theta, wk.go_grad)
        blended_gradient(wk.diff, geo.angle_weight, st.gamma, st.k, wk.go_grad, geo.go_scale,
                         wk.grad_S, wk.grad)
    else:
        log_potential_gradient(wk.diff, st.gamma, st.k, wk.grad_S, wk.grad)
    if mot.lever_power > 0.0:
        levers = wk.levers
        lever_norms(wk.local, geo.n_theta, levers)
        for i in range(n):
            grad[i] /= max(levers[i], 1.0) ** mot.lever_power
    # never further than the largest remaining difference: on long chains √γ is spread over
    # thousands of angles, and a 0.2·√γ° step would overshoot every one of them
    return min(stp.step_cap, stp.near_goal * math.sqrt(st.gamma) * (math.pi / 180.0),
               _max_abs(wk.diff, 1.0))


@inner
def _guarded_step(st, wk, geo, stp, mot, cont, guard):
    """Halve the step until no pair overlaps at its end (and, under continuous motion, along the
    whole straight torsion-space motion); the trial state is left in wk.trial/t_local/t_forces.
    Returns (accepted, log β of the trial).

    Under continuous motion a trial is judged on the near list first (``_near_verdict``): an
    overlap at its end, then the swept certificate, and the O(p²) pair term only for a trial that
    passed both, and not even there: that trial's pair term is left pending (st.pair_pending) for
    ``_pair_term_of_trial``, once the sliding step has chosen between trials. Without a usable
    list the pair term comes first; either way the same trials pass."""
    w, trial, step, dwt = wk.w, wk.trial, wk.step, wk.dwt  # locals: no tuple access in the loops
    chain = Sweep(geo.lengths, geo.n_theta, geo.radii, geo.min_sep)  # what the swept guard moves
    n = w.shape[0]
    S_t = 0.0
    st.halvings = 0
    st.pair_pending = 0
    for h in range(stp.max_halvings + 1):
        for i in range(n):
            trial[i] = w[i] + step[i]
        clamp_theta(trial, geo.n_theta, THETA_MARGIN, math.pi - THETA_MARGIN)
        verdict = _near_verdict(st, wk, geo, mot, h) if cont else NEAR_UNKNOWN
        if verdict == NEAR_CLEAR:
            for i in range(n):
                dwt[i] = trial[i] - w[i]
            st.clearance, _, _ = swept_clearance_listed(
                w, dwt, chain, wk.local,
                wk.t_local, mot.sub_len, 2.0 * mot.margin, st.move, wk.mwork,
                ((wk.tight, st.n_tight, _near_need(mot)), (wk.near, st.n_near, st.near_eff)))
            st.least = -1.0
            if st.clearance > 0.0:  # no overlap at the end either (the near list said so)
                st.least = 1.0  # > 0; the pair term's own value comes with it
                st.pair_pending = 1
        elif verdict == NEAR_UNKNOWN:
            S_t, st.least = _chain_state(trial, geo, wk.t_local, wk.t_forces, wk.pw)
            if cont and st.least > 0.0:
                for i in range(n):
                    dwt[i] = trial[i] - w[i]
                if h > 0:  # halved: the move shrank (the cap's measure holds for h = 0)
                    st.move = superposed_max_move(wk.t_local, wk.local)
                # no usable list: every pair read, as swept_clearance reads them (the listed
                # kernel with its lists off, so the driver compiles one swept guard, not two)
                st.clearance, _, _ = swept_clearance_listed(
                    w, dwt, chain, wk.local,
                    wk.t_local, mot.sub_len, 2.0 * mot.margin, st.move, wk.mwork,
                    ((wk.tight, np.int64(-1), 0.0), (wk.near, np.int64(-1), 0.0)))
                if not st.clearance > 0.0:
                    st.least = -1.0
        if st.least > 0.0 or not guard:
            return True, S_t
        st.halvings += 1
        for i in range(n):
            step[i] *= 0.5
    return False, S_t


@inner
def _near_need(mot):
    """Å beyond contact a step's pair lists must reach: the bead cap twice (a pair's two beads),
    a sub-step (the swept certificate's margin) and the sliding gap."""
    return 2.0 * mot.bead_cap + mot.sub_len + SLIDE_GAP


@inner
def _near_list(st, wk, geo, mot):
    """Make the pair lists good for the current state: st.near_eff, how far (Å) beyond contact
    every pair off the near list lies (−inf: no list), and the tight list.

    The near list (a Verlet list, wk.near) holds the pairs within ρ_m + ρ_j + ``skin`` of the
    state it was built at; since then no bead moved more than D under one rigid alignment, so no
    distance changed by more than 2D: it is good for skin − 2D, and rebuilt (O(p²)) when that
    falls below ``_near_need``. D is first the steps' superposed largest moves added up
    (st.near_drift: chaining the steps' superpositions is one rigid alignment), and only when
    that is too large the superposition of the two states themselves. From the list, once per
    state, the tight list (wk.tight): its pairs within ρ_m + ρ_j + ``_near_need`` now, in pair
    order (n_tight −1: none)."""
    if not math.isnan(st.near_eff):
        return
    need = _near_need(mot)
    skin = max(NEAR_SKIN, 2.0 * need + 1.0)
    eff = -np.inf
    if st.n_near >= 0:
        eff = skin - 2.0 * st.near_drift - 1e-6
        if eff < need:
            st.near_drift = superposed_max_move(wk.local, wk.x_near)
            eff = skin - 2.0 * st.near_drift - 1e-6
    if eff < need:
        st.n_near = near_pairs(wk.local, geo.radii, geo.min_sep, 0.5 * skin, wk.near)
        copy2(wk.x_near, wk.local)
        st.near_drift = 0.0
        eff = skin if st.n_near >= 0 else -np.inf
    st.near_eff = eff
    st.n_tight = -1
    if eff >= need:
        st.n_tight = near_sublist(wk.local, geo.radii, wk.near, st.n_near, need, wk.tight)


@inner
def _near_verdict(st, wk, geo, mot, h):
    """Judge the trial in wk.trial on the near list: NEAR_OVERLAP (a pair overlaps at its end;
    st.least ≤ 0 says by how much), NEAR_CLEAR (none does: the same verdict as the full pair
    term at O(near) instead of O(p²), since no pair off the list can close its gap by a move
    within the list's reach) or NEAR_UNKNOWN (the move is too long for the list, or there is
    none). The trial's beads are left in wk.t_local and, after a halving, its superposed move in
    st.move (the first trial's is the bead cap's measure). The first trial's beads are the ones
    ``cap_bead_move`` built from the same clamped angles when the cap held (st.move ≤ bead_cap);
    they are not built again."""
    if h == 0 and st.move <= mot.bead_cap:
        move = st.move  # the bead cap (cap_bead_move) has just built this trial's beads in t_local
    else:
        nerf(geo.lengths, wk.trial[:geo.n_theta], wk.trial[geo.n_theta:], wk.t_local)
        move = superposed_max_move(wk.t_local, wk.local)
        if h > 0:
            st.move = move
    if not move <= mot.bead_cap:
        return NEAR_UNKNOWN
    _near_list(st, wk, geo, mot)
    if st.n_tight < 0 or not _near_need(mot) > 2.0 * move:
        return NEAR_UNKNOWN
    least = near_least(wk.t_local, geo.radii, wk.tight, st.n_tight)
    if least <= 0.0:
        st.least = least
        return NEAR_OVERLAP
    return NEAR_CLEAR


@inner
def _slide(st, wk, geo, stp, mot, accepted, S_t):
    """The guard halved the step more than mot.slide_after times (or could not take it): slide along
    the contacts instead (``slide_step``), if that is taken with fewer halvings; else the halved
    step after all. Returns (accepted, log β of the trial)."""
    step = wk.step
    copy1(step, wk.step0)
    _near_list(st, wk, geo, mot)  # the tight list reaches _near_need > SLIDE_GAP
    if slide_step_listed(wk.local, step, geo.radii, geo.min_sep, geo.n_theta, SLIDE_GAP, wk.push,
                         wk.grad_S, wk.tight, st.n_tight) == 0:
        return accepted, S_t  # no contact to slide along: the trial state is the halved step's
    halved, move, clearance, least = st.halvings, st.move, st.clearance, st.least
    pending = st.pair_pending
    k_trial, k_local, k_forces = wk.kept
    if accepted:  # keep the halved plain step's trial state, should it be the better one
        copy1(k_trial, wk.trial)
        copy2(k_local, wk.t_local)
        copy2(k_forces, wk.t_forces)
    st.move = cap_bead_move(wk.w, step, geo.lengths, geo.n_theta, wk.local, mot.bead_cap,
                            wk.dwt, wk.t_local)
    on = mot.bead_cap > 0.0  # True (a slide is a continuous step), typed as the loop's flags:
    ok, S_s = _guarded_step(st, wk, geo, stp, mot, on, on)  # one compiled guarded step
    if ok and (not accepted or st.halvings < halved):
        return True, S_s
    if not accepted:
        return False, S_s
    # the halved plain step was better: take its trial state back
    copy1(wk.trial, k_trial)
    copy2(wk.t_local, k_local)
    copy2(wk.t_forces, k_forces)
    st.halvings, st.move, st.clearance, st.least = halved, move, clearance, least
    st.pair_pending = pending
    return True, S_t


@piece
def _pair_term_of_trial(st, wk, geo):
    """The pair term (log β, least excess, forces) of the trial taken, if the guard left it
    pending; returns log β."""
    mode, bounds, bufs, totals, leasts, blocks = wk.pw  # wk.t_local: the trial's beads already
    S_t, st.least = _pair_term_if(blocks, mode, wk.t_local, geo.radii, geo.min_sep, wk.t_forces,
                                  bounds, bufs, totals, leasts)
    st.pair_pending = 0
    return S_t


@piece
def _at_goal(wk, stp):
    """The RMSD half of convergence (γ < gamma_tol is the other): off when rmsd_tol ≤ 0."""
    return stp.rmsd_tol <= 0.0 or superposed_rmsd(wk.local, wk.native) < stp.rmsd_tol


@piece
def _blocked(st, esc):
    """No step could be taken (outside a walk). Returns NEXT (a stall like any other: escape or
    roll back) or STOP (stuck)."""
    if esc.strategy != ESCAPE_NONE and (st.n_esc < esc.max_escapes or st.pending >= 0):
        st.blocked = 1
        return NEXT
    st.status = STUCK
    return STOP


@piece
def _accept(st, rec, wk, rd, geo, esc, trk, S_t, cont, guard):
    """Make the trial state the current one, move the pose (eq. 3.13) and record the move."""
    w, trial, angle_path, pose = wk.w, wk.trial, rec.angle_path, wk.pose
    n = w.shape[0]
    for i in range(n):
        angle_path[i] += abs(trial[i] - w[i])
    if not cont:
        st.move = superposed_max_move(wk.t_local, wk.local)
    copy1(w, trial)
    copy2(wk.local, wk.t_local)
    st.near_eff = np.nan
    st.near_drift += st.move if cont else np.inf
    if not guard:
        rec.counts[0] += _new_overlaps_if(wk.ft.robots, wk.local, geo, rd)
    copy2(wk.forces, wk.t_forces)
    st.S = S_t
    for r in range(6):
        pose[r] -= trk.pose_rate * 2.0 * (pose[r] - trk.pose_goal[r])  # eq. 3.13, plain descent
    st.s += 1
    st.work += 1
    rec.series[st.s, SER_MOVE] = st.move
    rec.series[st.s, SER_CLEARANCE] = st.clearance if cont else np.nan
    escape_accepted(st, esc)  # what the strategies do after a step: _escapes


@piece
def _workspace(w0, w_goal, geo, trk, sen, esc, rec, cont, n_series, ft):
    """Every array one run works in."""
    n = w0.shape[0]
    p = geo.lengths.shape[0] + 1
    nb = sen.bounds.shape[0] - 1
    pw = (sen.pair_mode, sen.bounds, np.zeros((nb if sen.pair_mode != PAIRS_SERIAL else 0, p, 3)),
          np.zeros(nb), np.zeros(nb), ft.blocks)
    n_close = min(p * (p - 1) // 2, PAIRS_PER_BEAD * p) if cont else 1
    n_sub_max = MAX_SUBSTEPS + 1 if cont else 1
    mwork = (np.empty(n), np.empty((n_sub_max, p, 3)), np.empty(MAX_SUBSTEPS),
             np.empty((n_close, 2), dtype=np.int64), np.empty(n_close))
    pose = trk.pose0.copy()
    native = np.empty((p, 3))  # the goal conformation (flips turn the goal by 2π: the same one)
    nerf(geo.lengths, w_goal[:geo.n_theta], w_goal[geo.n_theta:], native)
    return Work(
        w=w0.copy(), goal=w_goal.copy(), trial=np.empty(n), diff=np.empty(n),
        grad_S=np.empty(n), grad=np.empty(n), step=np.empty(n),
        local=np.empty((p, 3)), forces=np.empty((p, 3)), t_local=np.empty((p, 3)),
        t_forces=np.empty((p, 3)), pose=pose, flips=np.empty(max(esc.n_flip, 1), dtype=np.int64),
        walk_dir=np.zeros(n), caps=np.empty(n), levers=np.empty(n), dwt=np.empty(n),
        best_g=np.empty(n_series), pw=pw, mwork=mwork,
        s_w=w0.copy(), s_goal=w_goal.copy(), s_first=rec.first_step.copy(), s_pose=pose.copy(),
        push=np.zeros((p, 3)), step0=np.empty(n),
        kept=(np.empty(n), np.empty((p, 3)), np.empty((p, 3))),
        near=np.empty((n_close, 2), dtype=np.int64), native=native, x_near=np.empty((p, 3)),
        tight=np.empty((n_close, 2), dtype=np.int64), go_forces=np.zeros((p, 3)),
        go_grad=np.zeros(n), ft=ft)


@piece
def _readings(n, p, sen):
    m = p if (sen.partial or sen.noise_std > 0.0) else 0
    return Readings(np.empty(p, dtype=np.int64), np.empty(p, dtype=np.int64), np.zeros((m, m)),
                    np.zeros((m, m)), np.zeros((m, m)), np.empty(n), np.empty((p, 3)),
                    np.empty((p, 3)), np.empty(n), np.zeros((m, m), dtype=np.bool_))


@piece
def _finish(st, rec, wk, geo):
    """Close the pending escape, end at its stall if the budget ran out inside a failed attempt,
    and store the last frame."""
    if st.pending >= 0:
        r = rec.esc_rec[st.pending]
        r[ER_GAMMA_AFTER] = st.gamma
        r[ER_WORK] = st.work - r[ER_WORK]
        r[ER_ACCEPTED] = 1.0 if (st.status == CONVERGED or st.gamma < st.snap_gamma) else 0.0
        if r[ER_ACCEPTED] == 0.0:
            # the budget ran out inside an attempt that had not beaten its stall: the path ends
            # at the stall (the best state it knows), not half-way through the attempt
            _roll_back(st, rec, wk, geo)
    if st.n_frames == 0 or rec.frame_steps[st.n_frames - 1] != st.s:
        _store_frame(st, rec, wk.w, wk.pose)


def drive_chain(w0, w_goal, geo, stp, mot, esc, trk, sen, rec):
    """:func:`_drive` compiled for what this run uses (``Features``): a protein fold compiles
    neither the robots' readings nor the contact tier, and a chain under PARALLEL_FROM beads not
    the pair loop's blocks."""
    return _drive(*drive_args(w0, w_goal, geo, stp, mot, esc, trk, sen, rec))


def drive_args(w0, w_goal, geo, stp, mot, esc, trk, sen, rec) -> tuple:
    """:func:`_drive`'s arguments for ``chain_inputs``' packed inputs: those and the run's
    ``Features``."""
    ft = Features(True if (sen.partial or sen.noise_std > 0.0) else None,
                  True if geo.go_scale > 0.0 else None,
                  True if sen.pair_mode != PAIRS_SERIAL else None)
    return w0, w_goal, geo, stp, mot, esc, trk, sen, rec, ft


# what a second process compiles of a cold driver while this one compiles the rest (``_split``):
# the guarded step and the sliding step (with all they call, a third of the driver's compile),
# which the loop reaches last
HALF = ("_guarded_step", "_slide")


@numba.njit(nogil=True, fastmath=False, error_model="numpy", no_cpython_wrapper=True,
            no_cfunc_wrapper=True)
def compile_half(w0, w_goal, geo, stp, mot, esc, trk, sen, rec, ft, go):
    """Never run, only compiled (``.compile`` on :func:`_drive`'s argument types and a boolean):
    calls the kernels named in ``HALF`` as :func:`_drive` does, on the same prologue, so they are
    compiled, and cached, for the signatures the driver will ask for."""
    geo = geometry_ref(geo)
    rec = records_ref(rec)
    guard = sen.noise_std == 0.0
    cont = mot.bead_cap > 0.0 and guard
    wk = _workspace(w0, w_goal, geo, trk, sen, esc, rec, cont, rec.series.shape[0], ft)
    st = rec.state[0]
    if go:
        accepted, S_t = _guarded_step(st, wk, geo, stp, mot, cont, guard)
        accepted, S_t = _slide(st, wk, geo, stp, mot, accepted, S_t)
        return S_t
    return 0.0


@jit
def _drive(w0, w_goal, geo, stp, mot, esc, trk, sen, rec, ft):
    """The whole run of a chain on the torsion APF (eqs. 3.11-3.13), all steps in one call.

    Rules (``stp.rule``): normalized, max |Δw_i| = min(step_cap, near_goal·√γ °); fixed, the
    literal first order Δw = −dt ∇φ̌ (radians); clipped; lever (method §3). Every accepted step
    keeps all pairs with j − m ≥ min_sep apart: a trial step that overlaps is halved, at most
    max_halvings times. With a bead cap (``mot``) every step is shrunk until no bead moves more
    than the cap after superposition and is accepted only if the whole straight torsion-space
    motion is certified free of overlap (method §8). Stalls and escapes: method §9.

    rec.series (max_steps+1, 9): γ [deg²], log β, log φ̂, φ̌, k, Q, halvings, largest bead move
    (Å), swept clearance (Å) — row s is the state after s accepted steps; rows past the final s
    belong to rolled-back attempts. rec.esc_rec (max_escapes, 6): stall step, strategy, γ at
    stall, γ at next stall/end, accepted, steps spent. rec.state (1,) ``DRIVER_STATE``, zeroed by
    the caller: the loop's scalars, left as they ended. Converged: γ < gamma_tol and, when
    stp.rmsd_tol > 0, the superposed C-alpha RMSD to the goal conformation below it.
    Returns (status, steps, n_frames, n_escapes, work_steps, final γ).
    """
    np.random.seed(esc.seed)
    geo = geometry_ref(geo)
    rec = records_ref(rec)
    n = w0.shape[0]
    p = geo.lengths.shape[0] + 1
    guard = sen.noise_std == 0.0  # noisy robots act on their readings and may collide (counted)
    cont = mot.bead_cap > 0.0 and guard
    wk = _workspace(w0, w_goal, geo, trk, sen, esc, rec, cont, rec.series.shape[0], ft)
    rd = _readings(n, p, sen)
    st = rec.state[0]  # the caller's zeroed array (``_records.Records``): it outlives this view
    st.clearance = np.nan
    st.crawl_left = esc.crawl_windows
    st.snap_gamma = np.inf
    st.snap_k = 1.0
    st.k = 1.0
    st.pending = -1
    st.status = MAX_STEPS
    st.n_near = -1
    st.n_tight = -1
    st.near_eff = np.nan
    st.near_drift = np.inf
    cutoff2 = trk.cutoff * trk.cutoff
    st.S, st.least = _chain_state(wk.w, geo, wk.local, wk.forces, wk.pw)
    if not st.least > 0.0:  # the start itself overlaps: record it and stop
        goal_offsets(wk.w, wk.goal, geo.n_theta, geo.wrap_phi, wk.diff)
        rec.series[0, SER_GAMMA] = gamma_deg2(wk.diff)
        rec.series[0, SER_Q] = _track_contacts(wk.local, trk.contact_i, trk.contact_j, cutoff2, st.s,
                                           rec.first_step)
        rec.series[0, SER_K] = 1.0
        rec.series[0, SER_HALVINGS] = 0.0
        _store_frame(st, rec, wk.w, wk.pose)
        return STUCK, 0, 1, 0, 0, rec.series[0, SER_GAMMA]
    threads = 0  # the pair loop's thread count last set from st.threads
    while True:
        if st.threads > 0 and st.threads != threads:  # the caller shares the cores out anew
            threads = st.threads
            set_threads(np.int32(threads))
        st.gamma = _attraction(wk, geo)
        if not (math.isfinite(st.gamma) and math.isfinite(st.S)):
            st.status = NUMERICAL
            break
        if st.walk_left == 0 and not (sen.partial or sen.noise_std > 0.0):
            st.k = adapted_k(st.gamma, st.k, st.S, stp.gamma_tol)
        lph = log_phi_hat(st.gamma, st.k, st.S)
        pc, sig = phi_check(lph, st.k)
        q_now = _track_contacts(wk.local, trk.contact_i, trk.contact_j, cutoff2, st.s, rec.first_step)
        _record(st, rec, wk, trk, lph, pc, q_now)
        if st.gamma < stp.gamma_tol and _at_goal(wk, stp):
            st.status = CONVERGED
            break
        if st.s >= stp.max_steps:
            st.status = MAX_STEPS
            break
        if esc.max_work > 0 and st.work >= esc.max_work:
            st.status = MAX_WORK
            break
        if st.stop != 0:  # the caller (another thread) no longer needs this run
            st.status = CANCELLED
            break
        if _window_ends(st, esc):  # the rare path is a call of its own, off the hot loop
            act = _stall_test(st, rec, wk, geo, esc, cont, mot.bead_cap)
            if act == STOP:
                break
            if act == NEXT:
                continue
        cap = _direction(st, wk, rd, geo, stp, sen, esc, mot)
        if not shape_step(st, wk, geo, stp, cap, pc, sig):  # the step rule: _steps
            st.status = STUCK
            break
        if cont:  # no bead moves more than the bead cap (superposed)
            copy1(wk.step0, wk.step)
            st.move = cap_bead_move(wk.w, wk.step, geo.lengths, geo.n_theta, wk.local,
                                    mot.bead_cap, wk.dwt, wk.t_local)
        accepted, S_t = _guarded_step(st, wk, geo, stp, mot, cont, guard)
        if cont and st.walk_left == 0 and (not accepted or st.halvings > mot.slide_after):
            accepted, S_t = _slide(st, wk, geo, stp, mot, accepted, S_t)
        if accepted and st.pair_pending:
            S_t = _pair_term_of_trial(st, wk, geo)
        if not accepted:
            if walk_blocked(st, wk):  # a walk leg turns to a new random direction
                continue
            if _blocked(st, esc) == STOP:
                break
            continue
        _accept(st, rec, wk, rd, geo, esc, trk, S_t, cont, guard)
    _finish(st, rec, wk, geo)
    return st.status, st.s, st.n_frames, st.n_esc, st.work, st.gamma
