"""Fold a chain on the APF from a start conformation to its native structure."""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from ..core import geometry as G
from ..core.integrate import PARALLEL_FROM, ChainRun, compile_drivers, run_chain, tiny_chain
from ..errors import ParameterError, SelectionError
from .contacts import formation_sequence, formation_table, native_contacts
from .jams import describe, threading
from .params import FALLBACKS, UNFOLD_FACTOR, WORK_FACTOR, FoldParams  # noqa: F401 (re-exported)
from .alongside import side_by_side
from .energetics import model_energies
from .reverse import close_gaps, held_stages, reversed_unfolding
from .segments import (MAX_RESIDUES, contact_residues, nested_contact_sets, nested_contact_times,
                       nested_native_sets)
from .structure import Chain, closest_nonbonded

__all__ = ["FoldResult", "fold", "extended_start", "warm_up"]  # FoldParams: params.py

# the k escape with a short window, which folds the synthetic helix bundles of 1000 beads under
# the thesis's rule (docs/validation.md, Scale); a default of no length (one policy for all)
LONG_CHAIN_ESCAPE = {"escape": "k", "stall_window": 20}
MAX_FRAME_ATOMS = 10_000_000  # frames × residues kept by default (trajectory.pdb ≤ ~800 MB)


def auto_stride(p: int, max_steps: int) -> int:
    """The default frame stride: every step while at most MAX_FRAME_ATOMS C-alphas are kept
    (every chain up to 499 residues at the default 20 000 steps), else the smallest stride that
    keeps that bound. The path's guarantee is per step; written frames are this many steps apart."""
    return max(1, math.ceil(p * (max_steps + 1) / MAX_FRAME_ATOMS))


@dataclass
class FoldResult:
    """A fold: the chain, the run records and the formation-order analysis."""

    chain: Chain
    params: FoldParams
    run: ChainRun
    start: np.ndarray
    contacts: np.ndarray
    native_distance: np.ndarray
    table: np.ndarray
    table_count: np.ndarray
    sequence: list
    final_rmsd: float
    run_seconds: float
    radius: float
    start_label: str
    notes: list = field(default_factory=list)
    best_rmsd: float = math.nan  # smallest C-alpha RMSD over the stored frames, Å
    frame_stride: int = 1  # steps between stored frames (the resolved value of params.frame_stride)
    jam: dict | None = None  # not converged: the pair a direct motion would cross (jams.py)
    route: dict = field(default_factory=lambda: {"kind": "forward"})  # how the path was made

    @property
    def status(self) -> str:
        return self.run.status

    @property
    def steps(self) -> int:
        return self.run.steps

    def _beads(self, w: np.ndarray) -> np.ndarray:
        """The beads (p, 3), Å, of torsions ``w`` in the chain's own frame."""
        nt = self.chain.n_residues - 2
        return G.local_coords(self.chain.lengths, w[:nt], w[nt:])

    def frame_coords(self, frame: int | None = None) -> np.ndarray:
        """C-alpha coordinates (p, 3), Å, of a stored frame, superposed on the native."""
        return G.superpose(self._beads(self.run.frames[-1 if frame is None else frame]),
                           self.chain.coords)

    def trajectory(self) -> np.ndarray:
        """All stored frames (F, p, 3), Å, each superposed on the native."""
        return np.stack(list(self.frames_superposed()))

    def frames_superposed(self):
        """The stored frames one at a time, as :meth:`trajectory` holds them (no more than one
        frame's coordinates at once: a long chain's trajectory runs to hundreds of MB)."""
        onto = G.superposer(self.chain.coords)
        return (onto(self._beads(w)) for w in self.run.frames)

    def table_dict(self) -> dict:
        """{"a1": mean, "a1-a3": mean or None, …} over every element pair."""
        names = [s.name for s in self.chain.sses]
        out = {}
        for a in range(len(names)):
            for b in range(a, len(names)):
                key = names[a] if a == b else f"{names[a]}-{names[b]}"
                v = self.table[a, b]
                out[key] = None if not math.isfinite(v) else round(float(v), 3)
        return out


def extended_start(chain: Chain, theta_deg: float = 170.0, phi_deg: float = 180.0) -> np.ndarray:
    """The extended start: every θ = theta_deg, every φ = phi_deg (method §3), radians."""
    p = chain.n_residues
    return np.concatenate([np.full(p - 2, math.radians(theta_deg)),
                           np.full(p - 3, math.radians(phi_deg) % (2 * math.pi))])


_WARM: set = set()  # what warm_up compiled: "run", "blocks", "everything"


def warm_up(announce: bool = True, everything: bool = False, blocks: bool = False) -> float:
    """Load (or compile) the run kernel once, so ``run_seconds`` measures the run alone.

    The first call after an install compiles the numba kernels (docs/performance.md: about 30 s
    of CPU time, on two cores where there are: ``core/_split.py``) and caches them on disk,
    unless an editable install compiled them (``foldpath/_build.py``); later processes load them
    in well under a second. With ``announce``, a call that takes longer than a second says so on stderr, and how long it took.
    ``everything`` also compiles the kernels only the fallback unfolding uses (its straight join
    and formation steps) and the drivers of the contact tier and of the robots' partial
    information, which a run otherwise compiles when it first needs them (`foldpath warm-up`
    compiles everything). ``blocks``: the driver of chains of PARALLEL_FROM beads or more (the
    pair loop in blocks) instead of that of shorter chains; a run needs only one of the two.
    Returns the seconds spent.
    """
    global _WARM
    want = {"blocks"} if blocks else {"run"}
    if "everything" in _WARM or (not everything and want <= _WARM):
        return 0.0
    import sys
    import threading

    said = []

    def tell():
        said.append(True)
        print("foldpath: compiling the numba kernels once (cached for later runs) ...",
              file=sys.stderr, flush=True)

    timer = threading.Timer(1.0, tell) if announce else None
    t0 = time.perf_counter()
    if timer:
        timer.daemon = True
        timer.start()
    if everything:  # and what a plain fold does not compile: the unfolding's kernels, the
        # contact tier's and the robots' drivers, the free bodies' kernels
        from .reverse import warm_up_unfolding

        warm_up_unfolding(*tiny_chain())
        compile_drivers()
    else:
        compile_drivers(plain_only=True, blocks=blocks, serial=not blocks)
    seconds = time.perf_counter() - t0
    if timer:
        timer.cancel()
    if said:
        print(f"foldpath: kernels ready in {seconds:.1f} s", file=sys.stderr, flush=True)
    _WARM |= {"everything"} if everything else want
    return seconds


def choose_radius(chain: Chain, radius: float, beta_separation: int,
                  margin: float = 0.0) -> tuple[float, str | None]:
    """ρ, shrunk when the native's closest non-bonded pair is nearer than 2ρ + margin (the
    barrier's reach: margin is the continuous rule's sub-step, 0 for the thesis's rule)."""
    closest = closest_nonbonded(chain.coords, beta_separation)
    if 2 * radius + margin < closest:
        return radius, None
    new = math.floor(max(0.45 * closest - 0.5 * margin, 0.0) * 1000) / 1000
    return new, (
        f"the native has C-alpha atoms {closest:.2f} Å apart; radius shrunk from {radius} to {new} Å"
    )


def _start_angles(chain: Chain, params: FoldParams, start, start_label, notes: list):
    """(torsions, label) of the fold's start: the extended one, a Chain of the same residues, or
    angles (2p − 5,) in radians, each checked (real, finite, of the chain's length)."""
    p = chain.n_residues
    if start is None:
        return (extended_start(chain, params.start_theta_deg, params.start_phi_deg),
                start_label or "extended")
    if isinstance(start, Chain):
        if start.n_residues != p:
            raise SelectionError(
                f"start has {start.n_residues} residues, the native {p}; select the same range",
                start.source,
            )
        if start.residue_names != chain.residue_names:
            notes.append("the start's residue names differ from the native's")
        return start.torsions, start_label or f"pdb:{start.source}"
    raw = np.asarray(start)
    if raw.dtype.kind not in "iuf":  # a complex array would lose its imaginary part
        raise ParameterError(f"start must be an array of angles in radians (real numbers), "
                             f"not {type(start).__name__} of {raw.dtype}")
    w0 = raw.astype(float)
    if w0.shape != (2 * p - 5,):
        raise ParameterError(f"start must have 2p−5 = {2 * p - 5} angles")
    if not np.all(np.isfinite(w0)):
        raise ParameterError(f"start angle {int(np.flatnonzero(~np.isfinite(w0))[0])} is not "
                             "finite")
    return w0, start_label or "custom"


def fold(
    chain: Chain,
    params: FoldParams = FoldParams(),
    start: np.ndarray | Chain | None = None,
    start_label: str | None = None,
    progress=None,
) -> FoldResult:
    """Fold ``chain`` from ``start`` (extended by default) to its native torsions.

    Parameters
    ----------
    chain : the native chain (its SSEs define the formation table).
    params : :class:`FoldParams`.
    start : torsions (2p − 5,) radians, or a :class:`Chain` of the same residues.
    progress : optional callable taking one line of text, called when the forward run ends short
        and after every phase of the fallback's unfolding (the CLI prints them on stderr).
    """
    notes = list(chain.notes)
    p = chain.n_residues
    for name, sep in (("min_separation", params.min_separation),
                      ("beta_separation", params.beta_separation)):
        if sep >= p:  # no pair of residues is that far apart: nothing to track or guard
            raise ParameterError(f"{name} (--{name.replace('_', '-')}) {sep} leaves no pair of "
                                 f"the chain's {p} residues (at most {p - 1})", chain.source)
    w0, label = _start_angles(chain, params, start, start_label, notes)
    radius, note = choose_radius(chain, params.radius, params.beta_separation,
                                 params.step_rule().barrier_margin)
    if note:
        notes.append(note)
        warnings.warn(note, stacklevel=2)
    contacts = native_contacts(chain.coords, params.cutoff, params.min_separation,
                               positions=chain.positions if chain.breaks else None)
    nd = np.linalg.norm(chain.coords[contacts[:, 0]] - chain.coords[contacts[:, 1]], axis=1)
    radii = np.full(p, radius)
    warm_up(blocks=p >= PARALLEL_FROM)
    stride = params.frame_stride or auto_stride(p, params.max_steps)
    t0 = time.perf_counter()

    def forward(control):
        return run_chain(
            w0, chain.torsions, chain.lengths, radii,
            contacts=contacts, cutoff=params.cutoff, beta_separation=params.beta_separation,
            wrap_phi=params.wrap_phi, rule=params.step_rule(), escape=params.escape_policy(),
            frame_stride=stride, contact_tier=params.contact_tier(contacts, nd, p, chain.residue_names),
            angle_weights=params.gamma_weights(contacts, chain.coords, chain.residue_names),
            control=control,
        )

    def path_stride(steps):  # the forward run's rule, on the reversed pathway's own length
        return params.frame_stride or auto_stride(p, steps)

    def unfolding(control, said):
        return reversed_unfolding(chain, params, w0, radius, contacts, path_stride, said, control)

    say = progress or (lambda line: None)
    run = None
    if params.route == "model-stages":
        staged = _model_stages(chain, params, w0, radius, contacts, path_stride, notes, say)
        if staged is not None:
            run, route, stride = staged
    if run is None:
        if params.fallback == "unfold" and params.bead_cap > 0:
            run, unfolded = side_by_side(
                forward, unfolding, params.unfold_alongside, say,
                ended=lambda run: say(_forward_line(chain, params, run)),
                converged=lambda run: run.status == "converged" or _overlaps(run))
        else:
            run, unfolded = forward(None), None
        route = {"kind": "forward"}
        if unfolded is not None:
            run, route, stride = _unfold_instead(chain, run, unfolded, stride, path_stride, notes,
                                                 params.unfolding_work())
    overlaps = _overlaps(run)
    seconds = time.perf_counter() - t0
    if overlaps:
        notes.append("the start overlaps itself (two C-alpha closer than 2ρ): no step possible")
    table, count, _ = formation_table(contacts, run.first_step, chain.sses, p)
    seq = formation_sequence(table, chain.sses)
    nt = p - 2
    xf = G.local_coords(chain.lengths, run.final_w[:nt], run.final_w[nt:])
    final_rmsd = G.rmsd(xf, chain.coords)
    best = final_rmsd
    jam = None
    if run.status != "converged":
        best = min(G.rmsd(G.local_coords(chain.lengths, w[:nt], w[nt:]), chain.coords)
                   for w in run.frames)
        tried = sorted({e["strategy"] for e in run.escapes})
        notes.append(f"not converged ({run.status}): best RMSD on the path {best:.2f} Å, final "
                     f"{final_rmsd:.2f} Å; escapes tried: {', '.join(tried) or 'none'} "
                     f"({len(run.escapes)} attempts)")
        if run.steps > 0:
            jam = threading(chain, run.final_w, radius, beta_separation=params.beta_separation)
            if jam:
                notes.append(describe(jam, chain.chain_id))
    return FoldResult(
        chain=chain, params=params, run=run, start=w0, contacts=contacts, native_distance=nd,
        table=table, table_count=count, sequence=seq, final_rmsd=final_rmsd,
        run_seconds=seconds, radius=radius, start_label=label, notes=notes, best_rmsd=best,
        frame_stride=stride, jam=jam, route=route,
    )


def _model_stages(chain, params, w0, radius, contacts, path_stride, notes, say):
    """The model-stages route (``params.route``): the unfolding from the native held in the
    two-segment model's nested sets (``params.model_sets``: ``segments.nested_native_sets``,
    ``nested_contact_sets`` or ``nested_contact_times``; ``reverse.held_stages``), then unfolded
    to the start, read backwards. Returns (run, route record, stride), or None when the route
    cannot be taken (a chain the model does not take, or an unfolding that does not reach the
    start; said in the notes): the fold then takes the forward route."""
    p = chain.n_residues
    if p > MAX_RESIDUES or params.bead_cap <= 0:
        why = (f"the two-segment model takes chains of up to {MAX_RESIDUES} residues"
               if p > MAX_RESIDUES else "the route needs continuous motion (a bead cap)")
        notes.append(f"route model-stages not taken ({why}): the forward route instead")
        return None
    energies = model_energies(chain.residue_names, contacts, chain.heavy_atom_counts(contacts))
    pairs, sets = _stage_sets(p, contacts, energies, params)
    held = held_stages(chain, contacts, w0, sets, params.model_hold, pairs,
                       energies if params.model_hold_weights == "energy" else None)
    sizes = [int(s.sum()) for s in sets]
    say(f"model stages: {' ⊂ '.join(map(str, sizes))} of {p} residues held in turn while the "
        f"chain unfolds from the native")
    path, un, phases = reversed_unfolding(chain, params, w0, radius, contacts, path_stride, say,
                                          None, held)
    if path is None:
        notes.append(f"route model-stages: the held unfolding ended {un.status} short of the "
                     f"start; the forward route instead")
        return None
    join = path.steps - un.steps
    notes.append(f"this pathway is the unfolding from the native held in the two-segment model's "
                 f"stages ({' ⊂ '.join(map(str, sizes))} of {p} residues, {len(held)} held) and "
                 f"then unfolded to the start ({un.steps} steps), read backwards after {join} "
                 f"straight step{'s' if join != 1 else ''} from the start: formation times are "
                 f"the reverse of the order in which the unfolding last broke each contact")
    route = {"kind": "model-stages", "sets": sizes, "held_stages": len(held),
             "unfolding": _unfolding_record(un, phases, params.unfolding_work()),
             "join_steps": join}
    return path, route, path_stride(path.steps)


def _stage_sets(p, contacts, energies, params):
    """(the contacts each stage holds (bool (k, c)) or None for every contact between its
    residues, the stages' residues (bool (k, p))) of ``params.model_sets``; a reading of
    contacts fills the gaps of at most ``params.model_fill`` residues between its residues."""
    k = params.model_stages
    if params.model_sets in ("pairs", "contacts"):
        read = nested_contact_sets if params.model_sets == "pairs" else nested_contact_times
        held = read(p, contacts, energies, k)
        return held, close_gaps(contact_residues(p, contacts, held), params.model_fill)
    return None, nested_native_sets(p, contacts, energies, k,
                                    reached=params.model_sets == "reached")


def _unfolding_record(un, phases, budget):
    """The route record's account of an unfolding (summary.json ``route.unfolding``)."""
    return dict(status=un.status, steps=un.steps, work_steps=un.work_steps, work_budget=budget,
                n_escape_attempts=len(un.escapes), escapes=un.escapes, phases=phases)


def _overlaps(run):
    """The start overlaps itself: no step was possible, and no unfolding can reach it."""
    return run.status == "stuck" and run.steps == 0


def _forward_rmsd(chain, run):
    nt = chain.n_residues - 2
    return G.rmsd(G.local_coords(chain.lengths, run.final_w[:nt], run.final_w[nt:]), chain.coords)


def _forward_line(chain, params, run):
    """What a fold says when its forward flow ends short and the unfolding takes over."""
    return (f"forward flow ended {run.status} at {_forward_rmsd(chain, run):.2f} Å after "
            f"{run.work_steps} work steps; unfolding from the native (phases of "
            f"{params.unfold_phase_work} work steps, {params.unfolding_work()} in all)")


def _unfold_instead(chain, run, unfolded, stride, path_stride, notes, budget):
    """The forward flow jammed and the reversed unfolding (reverse.py) ran: returns the run to
    report (the reversed pathway if it was found, else the forward run), the route record and
    the stride of the run's stored frames."""
    fwd_rmsd = _forward_rmsd(chain, run)
    forward = dict(status=run.status, steps=run.steps, work_steps=run.work_steps,
                   final_rmsd=round(fwd_rmsd, 4), n_escape_attempts=len(run.escapes),
                   n_escapes=sum(e["accepted"] for e in run.escapes))
    path, un, phases = unfolded
    unfolding = _unfolding_record(un, phases, budget)
    if path is None:
        notes.append(f"the forward flow ended {run.status} at {fwd_rmsd:.2f} Å; the unfolding "
                     f"from the native to the start ended {un.status} too ({len(phases)} phase"
                     f"{'s' if len(phases) != 1 else ''}, {un.work_steps} work steps), so no "
                     f"pathway reached the native")
        return run, {"kind": "forward", "forward": forward, "unfolding": unfolding}, stride
    join = path.steps - un.steps
    path = replace(path, work_steps=path.work_steps + run.work_steps)  # the fold's work in all
    notes.append(f"the forward flow ended {run.status} at {fwd_rmsd:.2f} Å after "
                 f"{run.work_steps} work steps; this pathway is the APF flow from the native to the "
                 f"start ({un.steps} steps in {len(phases)} phase{'s' if len(phases) != 1 else ''})"
                 f" read backwards, after {join} straight step"
                 f"{'s' if join != 1 else ''} from the start: formation times are the reverse of "
                 f"the order in which the unfolding last broke each contact")
    return path, {"kind": "reversed-unfolding", "forward": forward, "unfolding": unfolding,
                  "join_steps": join}, path_stride(path.steps)
