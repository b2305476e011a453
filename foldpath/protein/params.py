"""The parameters of a fold: one declaration per parameter, with its doc.

Every field of :class:`FoldParams` is declared once, by :func:`param`: its default, its doc (the
help of its command-line option), the option's group and, for a parameter the core takes, the
core record and field it goes to (``StepRule`` or ``EscapePolicy``). Everything else is derived
from that declaration: the records the kernel takes (:meth:`FoldParams.step_rule`,
:meth:`FoldParams.escape_policy`, built by keyword), the options of ``foldpath fold``, ``batch``
and ``compare`` with their defaults, choices and help (``cli/options.py``), the API's keyword
overrides (``foldpath.fold(..., step_deg=0.5)``) and ``summary.json``'s "parameters" (by name).

A parameter the core takes has the core record's default unless the protein layer's differs on
purpose; those are :data:`PROTEIN_DEFAULTS`, each with its reason.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, asdict, dataclass, field, fields

import numpy as np

from ..core.integrate import ESCAPES, RULES, ContactTier, EscapePolicy, StepRule
from ..errors import ParameterError
from .energetics import (BURIAL_WEIGHTS, CONTACT_WEIGHTS, angle_weights, contact_energies,
                         contact_weights)
from .energetics import DEFAULTS as ATTRACTION

__all__ = ["FoldParams", "PROTEIN_DEFAULTS", "RECORDS", "WORK_FACTOR", "UNFOLD_FACTOR",
           "FALLBACKS", "UNFOLD_WEIGHTS", "GROUPS", "param", "option_name"]

WORK_FACTOR = 2  # default work budget: this many times max_steps (docs/validation.md, Real structures)
UNFOLD_FACTOR = 4  # default work budget of the fallback's unfolding, times max_steps (reverse.py)
# work steps of the forward flow after which the fallback's unfolding starts alongside it
# (alongside.py): 58 of 68 forward flows that converged on the structures measured needed fewer,
# every one that jammed used more than twice as many (docs/performance.md, long chains)
UNFOLD_ALONGSIDE = 10000
FALLBACKS = ("unfold", "none")  # what a fold whose forward flow jams does next (reverse.py)
# how a fold makes its pathway: the forward flow (with its fallback), or the unfolding held in
# the two-segment model's stages, read backwards (reverse.held_stages; method §11)
ROUTES = ("forward", "model-stages")
# how the model-stages route reads its stages from the model (method §11): the contacts whose
# probability of being formed has reached ½ by the stage (contacts; segments.nested_contact_times),
# every contact between residues each native with probability ≥ ½ (residues;
# segments.nested_native_sets), the contacts whose two residues are native together with
# probability ≥ ½ (pairs; segments.nested_contact_sets), or every contact between residues whose
# probability has reached ½ by the stage (reached; nested_native_sets(reached=True))
MODEL_SETS = ("contacts", "residues", "pairs", "reached")
# how a held stage weighs the contacts it holds: each by the model's own energy of the contact
# (energy; mean 1 over the stage, a contact the energy table makes repulsive not held), or all
# alike (uniform; method §11)
MODEL_HOLD_WEIGHTS = ("energy", "uniform")
# the fallback unfolding's per-angle weights in γ: the reciprocal of the forward flow's (an angle
# the forward flow pulls c times harder unfolds c times slower, so read backwards the regions the
# forward flow forms first still form first), or none (γ alone)
UNFOLD_WEIGHTS = ("reciprocal", "none")
RECORDS = {"step": StepRule, "escape": EscapePolicy}  # the core records a fold builds

# where a fold's default differs from the core record's on purpose: (value, reason)
PROTEIN_DEFAULTS = {
    "max_steps": (20000, "escapes need room to work in on real structures "
                         "(benchmarks/benchmark_escape.py); the core's 5000 suits short test chains"),
    "rmsd_tol": (0.5, "converged means at the native: on a long chain γ < 1 deg² summed over all "
                      "angles can still leave several Å through the lever arms; the core's 0 is "
                      "γ alone, the thesis's stop"),
    "bead_cap": (1.0, "a fold's path is a continuous motion the chain can make (docs/method.md "
                      "§8); the core's 0 is the thesis's rule, which checks only each step's end"),
    "escape": ("auto", "chosen from benchmarks/benchmark_escape.py over every shipped structure; "
                       "the core's random-walk is the thesis's escape"),
    "max_escapes": (100, "a fold's escapes are bounded by its work budget (max_work); the count is "
                         "a backstop set above what that budget allows on real structures; the "
                         "core's 40 is the bare record's"),
    "crawl_windows": (4, "under the bead cap a chain sliding past an obstacle while the guard "
                         "halves its steps is crawling, not at a minimum (docs/method.md §8); "
                         "the core's 0 is the plain stall test of the thesis and the robot chains"),
}

# the command-line option groups, in the order `foldpath fold --help` shows them
GROUPS = {
    "contacts": "contacts",
    "run": "run",
    "attraction": "attraction (native-contact energetics)",
    "step": "step rule (fine control)",
    "escape": "stalls and escapes (fine control)",
    "unfolding": "fallback unfolding (fine control)",
    "model": "the model-stages route (fine control)",
    "start": "start",
    "output": "output",
}


def param(default=MISSING, help: str = "", *, group: str = "run", to: str | None = None,
          core: str | None = None, option: str | None = None, choices=None,
          metavar: str | None = None, type=None):
    """One FoldParams field: its default, its doc and where it goes.

    default : the value; left out for a parameter the core takes (``to``): then the core
        record's own default, or :data:`PROTEIN_DEFAULTS`'s where the fold's differs on purpose.
    help : the doc, shown by ``--help`` (its default is appended there).
    group : the option group (:data:`GROUPS`).
    to : "step" or "escape": the core record (:data:`RECORDS`) the value goes to, by keyword.
    core : the record's field name when it is not the parameter's own.
    option : the option, ``--name-with-dashes`` unless given. choices, metavar, type : argparse's
        (type by default from the annotation: whole numbers ≥ 0, floats, comma lists for tuples).
    """
    if default is MISSING:
        if to is None:
            raise TypeError("a parameter the core does not take needs its own default")
        name = core  # filled in by _resolve once the field's name is known
        default = _CoreDefault(to, name)
    meta = {"help": help, "group": group, "to": to, "core": core, "option": option,
            "choices": choices, "metavar": metavar, "type": type}
    return field(default=default, metadata=meta)


class _CoreDefault:
    """Placeholder of a default read off the core record (resolved by :func:`_resolve`)."""

    def __init__(self, to, name):
        self.to, self.name = to, name


def _resolve(cls):
    """Give every field declared without a default its value, before ``dataclass`` reads the
    fields: PROTEIN_DEFAULTS's, else the core record's own field default (so each default is
    stated in one place)."""
    for name, f in list(vars(cls).items()):
        if hasattr(f, "metadata") and isinstance(f.default, _CoreDefault):
            to, core = f.default.to, f.default.name or name
            f.default = (PROTEIN_DEFAULTS[name][0] if name in PROTEIN_DEFAULTS
                         else getattr(RECORDS[to], core))
    return cls


def option_name(f) -> str:
    """The command-line option of a FoldParams field."""
    return f.metadata.get("option") or "--" + f.name.replace("_", "-")


def _checks(p: "FoldParams") -> list:
    """(ok, message) of every check the core records do not make themselves."""
    return [
        (p.max_steps >= 1, "max_steps must be ≥ 1"),
        (math.isfinite(p.cutoff) and p.cutoff > 0, "cutoff must be finite and > 0 Å"),
        (p.min_separation >= 1, "min_separation must be ≥ 1"),
        (math.isfinite(p.radius) and p.radius >= 0, "radius must be finite and ≥ 0 Å"),
        (p.beta_separation >= 2, "beta_separation must be ≥ 2"),
        (0 < p.start_theta_deg <= 180, "start θ must lie in (0, 180] degrees"),
        (math.isfinite(p.start_phi_deg), "start φ must be a finite number of degrees"),
        (p.seed >= 0, "seed must be ≥ 0"),
        (p.frame_stride >= 0, "frame stride must be ≥ 1 (0: automatic)"),
        (p.fallback in FALLBACKS, f"fallback must be one of {', '.join(FALLBACKS)}"),
        (p.route in ROUTES, f"route must be one of {', '.join(ROUTES)}"),
        (p.model_stages >= 1, "model_stages must be ≥ 1"),
        (p.model_sets in MODEL_SETS, f"model_sets must be one of {', '.join(MODEL_SETS)}"),
        (p.model_hold_weights in MODEL_HOLD_WEIGHTS,
         f"model_hold_weights must be one of {', '.join(MODEL_HOLD_WEIGHTS)}"),
        (math.isfinite(p.model_hold) and p.model_hold > 0, "model_hold must be finite and > 0"),
        (p.model_stage_work >= 1, "model_stage_work must be ≥ 1"),
        (p.model_fill >= 0, "model_fill must be ≥ 0"),
        (p.unfold_lever_power >= 0, "unfold_lever_power must be ≥ 0"),
        (p.unfold_phase_work >= 1, "unfold_phase_work must be ≥ 1"),
        (p.unfold_work >= 0, "unfold_work must be ≥ 0 (0: automatic)"),
        (p.unfold_slide_after >= 0, "unfold_slide_after must be ≥ 0"),
        (p.unfold_weights in UNFOLD_WEIGHTS,
         f"unfold_weights must be one of {', '.join(UNFOLD_WEIGHTS)}"),
        (p.unfold_alongside >= -1, "unfold_alongside must be ≥ -1 (-1: one after the other)"),
        (math.isfinite(p.contact_scale) and p.contact_scale >= 0,
         "contact_scale must be finite and ≥ 0 deg²/Å² (0: off)"),
        (math.isfinite(p.contact_range) and p.contact_range >= 0,
         "contact_range must be finite and ≥ 0 Å (0: none, the harmonic tier)"),
        (p.burial_weights in BURIAL_WEIGHTS,
         f"burial_weights must be one of {', '.join(BURIAL_WEIGHTS)}"),
        (p.contact_weights in CONTACT_WEIGHTS,
         f"contact_weights must be one of {', '.join(CONTACT_WEIGHTS)}"),
        (all(math.isfinite(v) and v >= 0 for v in (p.angle_burial, p.angle_span,
                                                    p.angle_stiffness, p.angle_energy)),
         "angle_burial, angle_span, angle_stiffness and angle_energy must be finite and ≥ 0"),
    ]


def _whole_numbers(p: "FoldParams") -> None:
    """Every ``int`` field as a Python int: a whole float (40000.0, 4e4, numpy's integers, a
    value read from JSON) is taken as the int it is; anything else is a ParameterError, not a
    TypeError deep inside the run."""
    for f in fields(p):
        if f.type != "int":
            continue
        v = getattr(p, f.name)
        whole = isinstance(v, (int, np.integer)) or (
            isinstance(v, (float, np.floating)) and math.isfinite(v) and float(v).is_integer())
        if isinstance(v, (bool, np.bool_)) or not whole:
            raise ParameterError(f"{f.name} must be a whole number, not {v!r}")
        if abs(int(v)) > INT_LIMIT:  # the kernels hold it in 64 bits
            raise ParameterError(f"{f.name} {int(v)} is too large (at most {INT_LIMIT})")
        object.__setattr__(p, f.name, int(v))


INT_LIMIT = 2**62  # the largest whole-number parameter (kernels add to it in 64-bit integers)


def _real_numbers(p: "FoldParams") -> None:
    """Every ``float`` field as a Python float (an int or a numpy number is taken as the float it
    is): numba compiles a kernel anew for an integer argument, and batch workers that did so at
    once would write their cache entries under the same numbers. A bool or a non-number is a
    ParameterError."""
    for f in fields(p):
        if f.type != "float":
            continue
        v = getattr(p, f.name)
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer,
                                                                np.floating)):
            raise ParameterError(f"{f.name} must be a number, not {v!r}")
        object.__setattr__(p, f.name, float(v))


def _flags_and_lists(p: "FoldParams") -> None:
    """A ``bool`` field must be True or False (the text "no" would read as on), a ``tuple``
    field a sequence of names (a plain string would be read letter by letter); a list is
    taken as the tuple it holds."""
    for f in fields(p):
        v = getattr(p, f.name)
        if f.type == "bool":
            if not isinstance(v, (bool, np.bool_)):
                raise ParameterError(f"{f.name} must be True or False, not {v!r}")
            object.__setattr__(p, f.name, bool(v))
        elif f.type == "tuple":
            if isinstance(v, str) or not isinstance(v, (tuple, list)) or not all(
                    isinstance(x, str) for x in v):
                raise ParameterError(f"{f.name} must be a tuple of names, not {v!r}")
            object.__setattr__(p, f.name, tuple(v))


_ESCAPE_NAMES = tuple(e for e in ESCAPES if e not in ("auto", "none"))


@dataclass(frozen=True)
@_resolve
class FoldParams:
    """Every parameter of a fold; recorded by name in ``summary.json`` so a run can be redone.

    Each field is declared once below with its doc (``dataclasses.fields(FoldParams)[i]
    .metadata["help"]``, the help of its option in ``foldpath fold --help``); the step and
    escape parameters go by keyword to the core's :class:`~foldpath.core.integrate.StepRule`
    and :class:`~foldpath.core.integrate.EscapePolicy`, with their defaults, except
    :data:`PROTEIN_DEFAULTS`.
    """

    max_steps: int = param(to="step", help="step limit")
    cutoff: float = param(7.0, "native contacts: C-alpha pairs closer than this, Å",
                          group="contacts")
    min_separation: int = param(3, "native contacts need |i-j| >= this", group="contacts")
    radius: float = param(1.5, "C-alpha radius ρ, Å: pairs may not come closer than 2ρ (shrunk, "
                               "with a note, when the native itself has a closer pair)")
    beta_separation: int = param(2, "pairs at least this far apart along the chain enter β and "
                                    "the collision guard", group="step")
    wrap_phi: bool = param(False, "take φ differences on the shortest arc (off: plainly, as the "
                                  "thesis)")
    rule: str = param(to="step", choices=tuple(RULES), help=(
        "normalized: max 1° per angle per step, 0.2·√γ° near the goal; fixed: the literal "
        "first-order rule Δw = -dt ∇φ̌; clipped: each angle clipped to the cap (long chains); "
        "lever: clipped, caps shrunk by the lever arm each angle swings (very long chains)"))
    step_deg: float = param(to="step", group="step", help="largest change of an angle per step "
                                                          "(normalized, clipped, lever), degrees")
    near_goal: float = param(to="step", group="step", help="near the goal the largest change is "
                                                           "this × √γ degrees")
    dt: float = param(to="step", help="time step of --rule fixed (radians)")
    gamma_tol: float = param(to="step", group="step", help="convergence needs γ below this, deg²")
    rmsd_tol: float = param(to="step", metavar="Å", help=(
        "a run has converged when γ < --gamma-tol and its C-alpha RMSD to the native is below "
        "this (0: γ alone, the thesis's stop)"))
    max_halvings: int = param(to="step", group="step", help="the collision guard halves an "
                                                            "overlapping step at most this often")
    bead_cap: float = param(to="step", metavar="Å", help=(
        "largest bead move per step (superposed), every step's whole motion checked free of "
        "overlap: the path is a motion the chain can make (> 0 on the command line; "
        "--motion thesis for the thesis's rule, 0)"))
    sub_step: float = param(to="step", group="step", metavar="Å", help=(
        "largest bead move between two sub-points of the swept guard; the barrier keeps pairs "
        "this much beyond 2ρ"))
    slide_after: int = param(to="step", group="step", help=(
        "a step the guard halves more often than this is replaced by the sliding step along the "
        "contacts it presses on, if that needs fewer halvings"))
    lever_power: float = param(to="step", group="step", help=(
        "each angle's descent divided by its lever norm to this power (0: the plain gradient)"))
    start_theta_deg: float = param(170.0, "θ of the extended start, degrees", group="start")
    start_phi_deg: float = param(180.0, "φ of the extended start, degrees", group="start")
    escape: str = param(to="escape", core="strategy", choices=tuple(ESCAPES), help=(
        "local-minimum escape when a run stalls (γ fell < 1% over the stall window): flip turns "
        "the most blocked φ the other way round the circle; random-walk walks guarded random "
        "steps; k doubles k, so attraction outweighs the repulsion of all pairs; auto tries flip "
        "and a random walk in turn at a stall where the previous attempt failed; none stops with "
        "status 'stalled'"))
    stall_window: int = param(to="escape", help=(
        "a run is stalled when γ fell < --stall-fraction over this many steps while the "
        "collision guard left most steps whole"))
    stall_fraction: float = param(to="escape", group="escape",
                                  help="the stall test's least fall of γ over a window")
    max_escapes: int = param(to="escape", help="escape attempts at most")
    walk_steps: int = param(to="escape", group="escape",
                            help="guarded steps of one random-walk escape")
    walk_step_deg: float = param(to="escape", group="escape",
                                 help="a random-walk step's largest change per angle, degrees")
    n_flip: int = param(to="escape", group="escape", help="φ turned round by one flip escape")
    seed: int = param(to="escape", type=int, help="seed of every random choice")
    crawl_windows: int = param(to="escape", group="escape", help=(
        "windows in a row in which γ fell too little while the guard halved most steps (a crawl "
        "past an obstacle) given to the descent before they count as a stall"))
    auto_order: tuple = param(to="escape", group="escape", choices=_ESCAPE_NAMES,
                              metavar="S1,S2", help="the strategies auto tries in turn at one "
                                                    "stall")
    frame_stride: int = param(0, "keep every N-th step in trajectory.pdb (0: every step while "
                                 "the file holds at most 10 million C-alphas, i.e. up to 499 "
                                 "residues at 20000 steps; else the smallest stride that keeps "
                                 "that)", group="output", option="--frames", metavar="N")
    max_work: int = param(0, "steps of the path and of rolled-back escape attempts together at "
                             f"most (0: {WORK_FACTOR} × --max-steps); a run that reaches it ends "
                             "with status 'max_work' at its best stall")
    fallback: str = param("unfold", (
        "when the forward flow ends short of the native: unfold runs the same APF from the native "
        "to the start and, if that reaches the start, reports that motion read backwards as the "
        "pathway (said in the notes and summary.json 'route'); none keeps the jammed run"),
        choices=FALLBACKS)
    route: str = param("forward", (
        "forward: the APF flow from the start to the native (and its fallback); model-stages: "
        "the unfolding from the native held in the stages of the two-segment model's folding "
        "order (--model-stages nested sets of native contacts, each kept formed while the chain "
        "around it unfolds), read backwards, so that the model's early contacts form first "
        "(chains of up to 250 residues; longer ones take the forward route, with a note)"),
        choices=ROUTES)
    model_stages: int = param(6, "the model-stages route's nested sets", group="model")
    model_sets: str = param("contacts", (
        "what a stage holds: contacts, the native contacts whose probability of being formed has "
        "reached ½ by the stage's number of native residues (the model's reading of a unit's "
        "time, contact by contact); residues, every native contact between two residues the "
        "model has native with probability ≥ ½ each at the stage's number of native residues; "
        "pairs, the native contacts whose two residues it has native together with probability "
        "≥ ½ there; reached, every native contact between two residues whose probability of "
        "being native has reached ½ by the stage's number of native residues"),
        group="model", choices=MODEL_SETS)
    model_hold: float = param(50.0, "λ of the harmonic contact tier holding a stage's contacts, "
                                     "deg²/Å²", group="model")
    model_hold_weights: str = param("energy", (
        "how a stage holds its contacts: energy, each in proportion to the model's energy of the "
        "contact (mean 1 over the stage; one the energy table makes repulsive is not held), so "
        "the weakly bound ones give way first; uniform, all alike"), group="model",
        choices=MODEL_HOLD_WEIGHTS)
    model_stage_work: int = param(3000, "steps of one held stage at most", group="model")
    model_fill: int = param(3, (
        "a stage read on contacts (contacts, pairs) keeps native the dihedrals across every gap "
        "of at most this many residues between two of its contacts' residues, as the model's "
        "contiguous segments have them (3: the residues an i → i + 4 helical hydrogen bond "
        "spans; 0: only the dihedrals between two of them)"), group="model")
    unfold_lever_power: float = param(1.0, "the fallback unfolding's direction of every second "
                                           "phase (--lever-power of the others)", group="unfolding")
    unfold_phase_work: int = param(5000, "work steps of one unfolding phase", group="unfolding")
    unfold_work: int = param(0, f"work steps of the fallback's unfolding in all (0: "
                                f"{UNFOLD_FACTOR} × --max-steps)")
    unfold_slide_after: int = param(0, "the unfolding's --slide-after", group="unfolding")
    unfold_weights: str = param("reciprocal", (
        "the unfolding's per-angle weights in γ: reciprocal, 1/c of the forward flow's weights c "
        "(mean 1), so the angles the forward flow pulls hardest unfold last and, read backwards, "
        "form first; none, γ alone"), group="unfolding", choices=UNFOLD_WEIGHTS)
    unfold_alongside: int = param(UNFOLD_ALONGSIDE, (
        "start the fallback's unfolding on a second thread once the forward flow has spent this "
        "many work steps, so that a jammed forward flow's fallback is under way when it ends "
        "(0: at once; -1: only after the forward flow ends). The pathway is the same whatever "
        "the value: the forward flow's when it converges, else the unfolding's"),
        group="unfolding", type=int)
    contact_scale: float = param(ATTRACTION["contact_scale"], (
        "weight of the contact tier Σ ε (d - d⁰)² over the native contacts in the attraction "
        "(0: off)"), group="attraction", metavar="DEG2/Å2")
    contact_weights: str = param(ATTRACTION["contact_weights"], (
        "ε of each native contact in the tier: uniform, burial (its residues' native contacts), "
        "loop (1/ln|i-j|), mj (its residues' contact energy, Miyazawa & Jernigan 1996)"),
        group="attraction", choices=CONTACT_WEIGHTS)
    contact_range: float = param(ATTRACTION["contact_range"], (
        "range r of each native contact in the tier: r² ln(1 + ((d - d⁰)/r)²) in place of "
        "(d - d⁰)², harmonic near d⁰ with a force bounded by r, so a region pulls by how many "
        "contacts it has, not by how far they are (0: none, the harmonic tier)"),
        group="attraction", metavar="Å")
    angle_burial: float = param(ATTRACTION["angle_burial"], (
        "per-angle weights in γ, (1 + burial)^A: the angles of densely packed regions (their "
        "beads' native contacts) pulled harder"), group="attraction", metavar="A")
    angle_span: float = param(ATTRACTION["angle_span"], (
        "per-angle weights in γ, (1 + span)^B: the angles that many native contacts span (whose "
        "beads lie on either side) pulled harder"), group="attraction", metavar="B")
    angle_stiffness: float = param(ATTRACTION["angle_stiffness"], (
        "per-angle weights in γ, (1 + H/mean H)^S: the angles along which the native contacts "
        "are stiffest (H = Σ (∂d/∂w)² at the native) pulled harder"), group="attraction",
        metavar="S")
    angle_energy: float = param(ATTRACTION["angle_energy"], (
        "per-angle weights in γ, m^E: m the mean contact energy (Miyazawa & Jernigan 1996) of "
        "the native contacts of the angle's beads, mean 1, so the angles among strongly "
        "interacting (hydrophobic) contacts are pulled harder, however many contacts they have"),
        group="attraction", metavar="E")
    burial_weights: str = param(ATTRACTION["burial_weights"], (
        "what a native contact adds to its residues' burial count (--angle-burial): count, 1 "
        "each; mj, its sequence-specific contact energy (Miyazawa & Jernigan 1996), mean 1"),
        group="attraction", choices=BURIAL_WEIGHTS)

    def __post_init__(self):
        _whole_numbers(self)
        _real_numbers(self)
        _flags_and_lists(self)
        for ok, msg in _checks(self):
            if not ok:
                raise ParameterError(msg)
        try:
            self.step_rule()
            self.escape_policy()
        except ValueError as e:
            raise ParameterError(str(e))

    def _record(self, to: str) -> dict:
        """The fields that go to core record ``to``, by the record's own keywords."""
        return {f.metadata["core"] or f.name: getattr(self, f.name)
                for f in fields(self) if f.metadata.get("to") == to}

    def step_rule(self) -> StepRule:
        return StepRule(**self._record("step"))

    def escape_policy(self) -> EscapePolicy:
        """The core's EscapePolicy; a fold's work budget of 0 means WORK_FACTOR × max_steps."""
        return EscapePolicy(**{**self._record("escape"), "auto_order": tuple(self.auto_order),
                               "max_work": self.max_work or WORK_FACTOR * self.max_steps})

    def unfolding_work(self) -> int:
        """The fallback unfolding's work budget in all (its phases together): ``unfold_work``,
        or by default UNFOLD_FACTOR × max_steps for every length (no cap by pair
        evaluations: one would cut long unfoldings off short of convergence, method §9)."""
        return self.unfold_work or UNFOLD_FACTOR * self.max_steps

    def contact_tier(self, contacts: np.ndarray, distances: np.ndarray, p: int,
                     residue_names=None):
        """The forward flow's :class:`ContactTier` over the native contacts, None when off
        (``residue_names``: the p three-letter names, for ``contact_weights="mj"``)."""
        if self.contact_scale <= 0 or len(contacts) == 0:
            return None
        eps = contact_weights(contacts, p, self.contact_weights, residue_names)
        return ContactTier(contacts, distances, eps, self.contact_scale, self.contact_range)

    def gamma_weights(self, contacts: np.ndarray, coords: np.ndarray, residue_names=None):
        """The forward flow's per-angle weights in γ (native ``coords`` (p, 3); the residues'
        three-letter names for ``burial_weights="mj"``), None when unweighted."""
        if len(contacts) == 0:
            return None
        counts = e = None
        if (self.burial_weights == "mj" and self.angle_burial > 0) or self.angle_energy > 0:
            if residue_names is None:
                raise ParameterError("MJ contact energies need the residue names")
            e = contact_energies(residue_names, contacts)
            if self.burial_weights == "mj":
                counts = e / e.mean()
        with np.errstate(over="ignore", invalid="ignore"):
            c = angle_weights(contacts, len(coords), self.angle_burial, self.angle_span,
                              self.angle_stiffness, coords, burial_counts=counts,
                              energy=self.angle_energy, energies=e)
        if c is not None and not (np.all(np.isfinite(c)) and np.all(c > 0)):
            raise ParameterError("the per-angle weights overflow (--angle-burial, --angle-span, "
                                 "--angle-stiffness and --angle-energy raise counts to their "
                                 "power): give smaller exponents")
        return c

    def unfold_angle_weights(self, contacts: np.ndarray, coords: np.ndarray, residue_names=None):
        """The fallback unfolding's per-angle weights in γ (``unfold_weights``), None when
        unweighted: 1/c of :meth:`gamma_weights`' c, scaled to mean 1."""
        c = self.gamma_weights(contacts, coords, residue_names)
        if c is None or self.unfold_weights == "none":
            return None
        r = 1.0 / c
        return r * (len(r) / r.sum())

    def as_dict(self) -> dict:
        """Every parameter by name, JSON-ready (tuples as lists), so a run can be redone."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


def _parameters_doc(cls) -> None:
    """Append every field's doc to the class docstring (a numpydoc Parameters section), so the
    API reference lists each parameter with the doc of its one declaration."""
    import textwrap

    if cls.__doc__ is None:  # python -OO
        return
    lines = ["", "    Parameters", "    ----------"]
    for f in fields(cls):
        doc = f.metadata["help"].replace("\\", "\\\\").replace("|", "\\|").replace("*", "\\*")
        lines.append(f"    {f.name} : {f.type}, default {f.default!r}")
        lines += textwrap.wrap(doc, 92, initial_indent=" " * 8, subsequent_indent=" " * 8)
    cls.__doc__ = cls.__doc__.rstrip() + "\n" + "\n".join(lines) + "\n"


_parameters_doc(FoldParams)

