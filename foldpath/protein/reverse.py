"""The pathway of a jammed fold as the time-reverse of the APF flow from the native to the start.

When the forward flow (start → native) ends short of the native, the same kernel is run the
other way: from the native to the start, under the same step rule (except that a step the guard
halves at all may slide along its contacts: ``FoldParams.unfold_slide_after``, method §9),
collision guard and escape policy. Unfolding meets far fewer jams than folding (an expanding chain moves away from its own
segments where a collapsing one presses onto them; measured in docs/validation.md, "Real
structures"). If it reaches
the start, its recorded motion, read backwards, is a motion from the start to the native: every
step is the same straight torsion-space segment, walked the other way, so the bead cap and the
swept-clearance certificate of each step hold unchanged. The unfolding stops within the
convergence tolerances of the start, not on it; the remaining gap (a small fraction of a degree
per angle) is crossed by straight steps from the start, each within the bead cap and certified
by the kernel's own swept guard (``core.integrate.straight_join``, method §8).

The result is a pathway of the same kind as a forward one (frames, per-step series, first
formation of every native contact), but it is not the APF's gradient flow towards the native:
formation times are the order in which contacts are *last broken* in the unfolding, reversed.
``fold`` says so in the notes and in ``summary.json`` (``route``).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..core._kinematics import frame_contacts
from ..core.integrate import (SERIES_COLUMNS, ChainRun, ContactTier, EscapePolicy, run_chain,
                              straight_join)

__all__ = ["held_stages", "reversed_unfolding", "unfold", "join_runs"]

CHUNK = 512  # pathway frames read at a time while the pathway is composed (_compose): ~10 MB at 1000 beads


def reversed_unfolding(chain, params, w0, radius, contacts, frame_stride, progress=None,
                       control=None, held=()):
    """Unfold ``chain`` from its native to ``w0`` and return (pathway, unfolding, phases).

    pathway : a :class:`ChainRun` from ``w0`` to the native (status "converged"), or None when
        the unfolding does not reach ``w0`` or the join cannot be certified. The unfolding keeps
        every step; the pathway keeps every ``frame_stride(steps)``-th (a callable: the path's
        length is known only now) and its last, while formation steps are measured on all.
    unfolding : the unfolding's phases joined into one run (:func:`unfold`); phases: one record
        per phase (direction, status, steps, work).
    control : a :class:`~foldpath.core.integrate.RunControl` that another thread may stop (the
        unfolding then ends "cancelled" and no pathway is returned).
    held : stages run from the native before the unfolding proper (:func:`held_stages`).
    """
    un, phases = unfold(chain, params, w0, radius, contacts, progress, control, held)
    if un.status != "converged":
        return None, un, phases
    # a flip during the unfolding turns its goal by 2π: the conformation is the start's, the
    # angle is not; wind the unfolding's φ back so that its end meets w0 (the same conformations)
    un.frames -= _turns(un.final_w, w0, chain.n_residues - 2)  # in place: no second copy
    join = straight_join(w0, un.final_w, chain.lengths, radius, params.beta_separation,
                         params.bead_cap, params.sub_step)
    if join is None:
        return None, un, phases
    return _compose(chain, params, w0, join, un, contacts, frame_stride), un, phases


def warm_up_unfolding(w_from, w_to, lengths):
    """Compile the kernels of the straight join and of the formation steps on a tiny chain, for
    bond lengths both writable and read-only (a loaded chain's are read-only: numba compiles
    each kind on its own)."""
    p = lengths.shape[0] + 1
    frozen = np.array(lengths, dtype=float)
    frozen.setflags(write=False)
    for ls in (np.array(lengths, dtype=float), frozen):
        join = straight_join(w_from, w_to, ls, 1.0, 2, 1.0, 0.25)
        frame_contacts(ls, np.stack([w_from, w_to]), p - 2, np.zeros(1, dtype=np.int64),
                       np.full(1, p - 1, dtype=np.int64), 7.0, np.arange(2, dtype=np.int64),
                       np.full(1, -1, dtype=np.int64), np.empty(2))
    return join


def thin(run, stride):
    """``run`` with only the frames at multiples of ``stride`` steps and its last one."""
    if stride <= 1:
        return run
    keep = (run.frame_steps % stride == 0) | (run.frame_steps == run.frame_steps[-1])
    return replace(run, frames=run.frames[keep], frame_steps=run.frame_steps[keep],
                   poses=run.poses[keep])


def _turns(w, w0, nt):
    """Whole turns by which the φ of ``w`` are wound away from those of ``w0`` (θ: none)."""
    turns = np.zeros_like(w0)
    turns[nt:] = 2 * math.pi * np.round((w[nt:] - w0[nt:]) / (2 * math.pi))
    return turns


def close_gaps(sets, width: int) -> np.ndarray:
    """The residue sets ``sets`` (bool (k, p)) with every gap of at most ``width`` residues
    between two of a set's residues filled: a held stage's goal then keeps the dihedrals across
    it native, as the model's contiguous segments have them (0: the sets as they are)."""
    out = np.array(sets, dtype=bool, copy=True)
    for s in out:
        idx = np.flatnonzero(s)
        for a, b in zip(idx[:-1], idx[1:]):
            if 1 < b - a <= width + 1:
                s[a:b] = True
    return out


def held_stages(chain, contacts, w0, sets, hold, held=None, weights=None):
    """Stages of an unfolding that keep the residue sets ``sets`` (bool (k, p), nested, the
    smallest first) together, the largest first: (goal, tier) each, the goal's dihedrals native
    inside the set and ``w0``'s outside (every bond angle native), the tier pulling the stage's
    native contacts to their native distance (harmonic, λ = ``hold`` deg²/Å²), so that the set's
    segments stay in contact while the chain between them unfolds. The stage's contacts are
    ``held[j]`` (bool (k, c)) when given, else every contact between two of the set's
    residues. ``weights`` (c,): each contact held in proportion to its weight (negative ones as
    0: not held), scaled to mean 1 over the stage; None: all alike. A stage without a contact
    is left out."""
    p = chain.n_residues
    nt = p - 2
    nd = np.linalg.norm(chain.coords[contacts[:, 0]] - chain.coords[contacts[:, 1]], axis=1)
    out = []
    for j in range(len(sets) - 1, -1, -1):
        s = sets[j]
        both = held[j] if held is not None else s[contacts[:, 0]] & s[contacts[:, 1]]
        if not both.any():
            continue
        # θ stays native everywhere (the held stages turn dihedrals only): pulled towards the
        # start's nearly straight 170° against the held contacts, bond angles outside the set
        # were driven onto the straight clamp (180°), where the chain's frame degenerates
        goal = np.array(w0, dtype=float)
        goal[:nt] = chain.torsions[:nt]
        bond = np.flatnonzero(s[1:p - 2] & s[2:p - 1])  # φ_t about the bond t + 1 → t + 2
        goal[nt + bond] = chain.torsions[nt + bond]
        eps = np.ones(int(both.sum()))
        if weights is not None:
            w = np.maximum(np.asarray(weights, dtype=float)[both], 0.0)
            if w.mean() > 0:
                eps = w / w.mean()
        out.append((goal, ContactTier(contacts[both], nd[both], eps, float(hold), 0.0)))
    return out


def _held_runs(chain, params, radius, contacts, held, control):
    """The held stages from the native, each from where the last ended: (runs, end state)."""
    p = chain.n_residues
    cur, runs = chain.torsions, []
    rule = replace(params.step_rule(), rmsd_tol=0.0, max_steps=params.model_stage_work)
    for goal, tier in held:
        r = run_chain(cur, goal, chain.lengths, np.full(p, radius), contacts=contacts,
                      cutoff=params.cutoff, beta_separation=params.beta_separation,
                      wrap_phi=params.wrap_phi, rule=rule, escape=EscapePolicy(strategy="none"),
                      contact_tier=tier, control=control)
        runs.append(r)
        cur = r.final_w
        if r.status == "cancelled":
            break
    return runs, cur


def unfold(chain, params, w0, radius, contacts, progress=None, control=None, held=()):
    """The APF flow from the native to ``w0`` in phases of at most ``params.unfold_phase_work``
    work steps, each a kernel run from where the last one ended, alternating the fold's own
    direction (``params.lever_power``) and the lever-scaled one (``params.unfold_lever_power``),
    until one converges or ``params.unfolding_work()`` is spent.

    Why two directions: out of a compact native the plain direction (every angle at the rate of
    its distance to the goal) swings the long-lever angles, which grinds the chain's halves against
    each other, while the lever-scaled one moves the short-lever angles first and loosens the
    chain; once it is open, the lever-scaled direction crawls (the long levers of an open chain)
    and the plain one finishes (measured in method §9). Every phase has the same step rule
    (sliding after ``params.unfold_slide_after`` halvings), bead cap, swept guard and escape
    policy (phase i draws with seed + i), so the joined path keeps
    the guarantee; a φ wound by 2π by a flip stays wound (the next phase's goal is wound with it).
    ``progress``, if given, is called with one line of text after every phase; ``control`` (a
    ``RunControl``) is handed to every phase's kernel run, and no phase starts once it is stopped.
    ``held`` (:func:`held_stages`): stages run first, from the native, each at most
    ``params.model_stage_work`` steps without escapes; the phases then start where they ended.
    """
    p = chain.n_residues
    nt = p - 2
    powers = (params.lever_power, params.unfold_lever_power)
    total = params.unfolding_work()
    weights = params.unfold_angle_weights(contacts, chain.coords, chain.residue_names)
    runs, cur = _held_runs(chain, params, radius, contacts, held, control)
    phases = [dict(kind="held", status=r.status, steps=r.steps, work_steps=r.work_steps,
                   held_contacts=len(t.pairs), final_gamma=float(r.final_gamma))
              for r, (_, t) in zip(runs, held)]
    used = 0
    # every phase's frames go straight into one store, rows in step order; it is sized for the
    # whole budget (a step costs at least one work step), but only the rows written take memory
    store = np.empty((total + sum(r.steps for r in runs) + 2, 2 * p - 5))
    n_rows = 0
    for r in runs:
        rows = r.frames if n_rows == 0 else r.frames[1:]
        store[n_rows:n_rows + len(rows)] = rows
        n_rows += len(rows)
    runs = [replace(r, frames=None) for r in runs]
    n_held = len(runs)
    while used < total and not (runs and runs[-1].status == "cancelled"):
        i = len(runs) - n_held
        budget = min(params.unfold_phase_work, total - used)
        rule = replace(params.step_rule(), lever_power=powers[i % 2], max_steps=budget,
                       slide_after=params.unfold_slide_after)
        esc = replace(params.escape_policy(), max_work=budget, seed=params.seed + i)
        r = run_chain(cur, w0 + _turns(cur, w0, nt), chain.lengths, np.full(p, radius),
                      contacts=contacts, cutoff=params.cutoff,
                      beta_separation=params.beta_separation, wrap_phi=params.wrap_phi, rule=rule,
                      escape=esc, angle_weights=weights,
                      control=control)  # every step kept: thinned once it is known
        rows = r.frames if not n_rows else r.frames[1:]  # a phase starts at the last one's end
        store[n_rows:n_rows + len(rows)] = rows
        n_rows += len(rows)
        runs.append(replace(r, frames=None))
        phases.append(dict(kind="unfold", lever_power=powers[i % 2], status=r.status, steps=r.steps,
                           work_steps=r.work_steps, n_escape_attempts=len(r.escapes),
                           final_gamma=float(r.final_gamma)))
        used += max(r.work_steps, 1)
        if progress:
            kind = "plain" if i % 2 == 0 else "lever-scaled"
            progress(f"unfolding phase {i + 1} ({kind}): {r.status}, {r.steps} steps, "
                     f"γ {r.final_gamma:.3g} deg² from the start; {used} of {total} work steps")
        if r.status in ("converged", "cancelled"):
            break
        cur = r.final_w
    return join_runs(runs, store[:n_rows]), phases


def join_runs(runs, frames=None):
    """Consecutive kernel runs (each starting where the last ended) as one run: frames, per-step
    series and escapes on one step axis; work, steps and the path length summed; the status and
    final γ of the last. ``frames``: the joined frames when the caller holds them already (the
    runs' own are then not read)."""
    if len(runs) == 1:
        return runs[0] if frames is None else replace(runs[0], frames=frames)
    held = frames
    frames, fsteps, escapes = [runs[0].frames], [runs[0].frame_steps], list(runs[0].escapes)
    series = {k: [v] for k, v in runs[0].series.items()}
    off = runs[0].steps
    for r in runs[1:]:
        if held is None:
            frames.append(r.frames[1:])  # its first frame is the last run's end, already stored
        fsteps.append(r.frame_steps[1:] + off)
        for k in series:
            series[k].append(r.series[k][1:])
        escapes += [dict(e, step=e["step"] + off) for e in r.escapes]
        off += r.steps
    frames = np.concatenate(frames) if held is None else held
    return ChainRun(
        status=runs[-1].status, steps=int(off), work_steps=int(sum(r.work_steps for r in runs)),
        final_gamma=runs[-1].final_gamma, series={k: np.concatenate(v) for k, v in series.items()},
        frames=frames, frame_steps=np.concatenate(fsteps), poses=np.zeros((len(frames), 6)),
        first_step=runs[-1].first_step, escapes=escapes,
        angle_path=sum(r.angle_path for r in runs),
    )


def _compose(chain, params, w0, join, un, contacts, frame_stride):
    """The pathway: w0, the join's steps, then the unfolding's frames backwards, keeping every
    ``frame_stride(steps)``-th frame and the last (formation steps, Q and γ are measured on all).

    The whole pathway is never held: its frames are read from the unfolding's in chunks of
    CHUNK rows, in pathway order, and only the kept ones are copied out."""
    p = chain.n_residues
    nt = p - 2
    j_w, j_rows = join
    J, T = len(j_w), un.steps
    total = J + T
    # frames: w0 (step 0), every join step, then the unfolding's frames (step s ↦ T − s), the
    # unfolding's last frame (its step T) being the join's end, already stored
    src = np.flatnonzero(un.frame_steps < T)[::-1]  # the unfolding's rows, in pathway order
    rev_steps = T - un.frame_steps[src] + J
    frame_steps = np.concatenate([np.arange(J + 1), rev_steps]).astype(np.int64)

    def rows(sel):  # pathway frames at pathway rows ``sel`` (increasing)
        out = np.empty((len(sel), un.frames.shape[1]))
        head = sel <= J
        out[head] = np.concatenate([w0[None, :], j_w])[sel[head]]
        out[~head] = un.frames[src[sel[~head] - J - 1]]
        return out

    series = {name: np.full(total + 1, np.nan) for name in SERIES_COLUMNS}
    # per-step columns of the unfolding: its row s is the step that reached s from s − 1, which
    # reversed is the step from T − s + 1 … i.e. pathway row J + T − s + 1 for s = 1 … T
    s = np.arange(1, T + 1)
    for name in ("max_move", "swept_clearance", "halvings"):
        series[name][J + T - s + 1] = un.series[name][s]
    for name in ("log_beta", "k", "Q"):
        series[name][J + T - np.arange(T + 1)] = un.series[name][: T + 1]
    series["max_move"][1:J + 1] = j_rows[:, 0]
    series["swept_clearance"][1:J + 1] = j_rows[:, 1]
    series["halvings"][: J + 1] = 0
    first, q = np.full(len(contacts), -1, dtype=np.int64), np.empty(len(frame_steps))
    lengths = np.ascontiguousarray(chain.lengths, dtype=float)
    ci, cj = np.ascontiguousarray(contacts[:, 0]), np.ascontiguousarray(contacts[:, 1])
    for a in range(0, len(frame_steps), CHUNK):  # in order: ``first`` keeps the earliest step
        b = min(a + CHUNK, len(frame_steps))
        frames = rows(np.arange(a, b))
        frame_contacts(lengths, frames, nt, ci, cj, float(params.cutoff), frame_steps[a:b],
                       first, q[a:b])
        diff = frames - chain.torsions
        diff[:, nt:] = (diff[:, nt:] + math.pi) % (2 * math.pi) - math.pi  # the native, however wound
        series["gamma"][frame_steps[a:b]] = np.sum(np.degrees(diff) ** 2, axis=1)
    series["Q"][: J + 1] = q[: J + 1]  # the join's; the rest is the kernel's, reversed above
    series["k"][: J + 1] = un.series["k"][T]
    stride = frame_stride(total)
    keep = np.arange(len(frame_steps))
    if stride > 1:
        keep = np.flatnonzero((frame_steps % stride == 0) | (frame_steps == frame_steps[-1]))
    frames = np.empty((len(keep), un.frames.shape[1]))
    for a in range(0, len(keep), CHUNK):
        frames[a:a + CHUNK] = rows(keep[a:a + CHUNK])
    frame_steps = frame_steps[keep]
    return ChainRun(
        status="converged", steps=int(total), work_steps=int(un.work_steps + J),
        final_gamma=float(series["gamma"][total]), series=series, frames=frames,
        frame_steps=frame_steps, poses=np.zeros((len(frames), 6)), first_step=first,
        escapes=[],
    )
