"""What the commands share: option groups, value parsers, and turning options into a chain
and FoldParams. Commands import from here, never from the package root."""

from __future__ import annotations

import argparse
import math
import re
import shutil
import sys
import threading
import time
from pathlib import Path

from ..errors import ParameterError

__all__ = ["positive_int", "magnitude", "values_list", "read_list", "add_selection", "add_run",
           "add_params", "group", "fold_params", "load", "ProgressLine"]


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number")
    if v < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be ≥ 0")
    return v


def whole_number(text: str) -> int:
    """An integer; its range is FoldParams's to check, which names the bound (≥ 0, ≥ 1, ≥ -1)."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number")


def check_workers(args) -> None:
    """``--workers`` given as 0 or less: an error (not given: one per usable core)."""
    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers must be ≥ 1, not {args.workers}")


def model_number(text: str) -> int:
    """A model of a multi-model file: 1-based, as the file's MODEL records count."""
    v = whole_number(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: models are numbered from 1")
    return v


def magnitude(text: str) -> float:
    """Radians; accepts '4pi', '12.566', '20deg'."""
    t = text.strip().lower().replace("π", "pi")
    try:
        if t.endswith("deg"):
            return math.radians(float(t[:-3]))
        if t.endswith("pi"):
            return float(t[:-2] or 1) * math.pi
        return float(t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a magnitude (e.g. 4pi, 12.5, 720deg)")


def values_list(text):
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers")
    if not values:  # not "the defaults": a list that says nothing is a mistake
        raise argparse.ArgumentTypeError(f"{text!r} holds no number")
    return values


def read_list(path: str) -> list[str]:
    """IDs or paths, one per line; blank lines and # comments ignored."""
    try:
        lines = Path(path).read_text(encoding="utf-8-sig").splitlines()  # a BOM is not a name
    except OSError as e:
        raise ParameterError(f"cannot read the list ({e.strerror})", path)
    except UnicodeDecodeError:
        raise ParameterError("not a text file (a list is one ID or path per line)", path)
    items = [ln.split("#", 1)[0].strip() for ln in lines]
    items = [i for i in items if i]
    if not items:
        raise ParameterError("the list is empty", path)
    odd = next((i for i in items if any(not c.isprintable() for c in i)), None)
    if odd is not None:
        raise ParameterError(f"not a list of IDs or paths (a line holds control characters: "
                             f"{odd[:40]!r})", path)
    return items


def add_selection(p: argparse.ArgumentParser) -> None:
    g = group(p, "structure and regions")
    g.add_argument("--chain", help="chain ID (default: the first chain holding amino acids); "
                                   "several, e.g. A,B, are folded as one chain joined by virtual links")
    g.add_argument("--gaps", choices=["bridge", "refuse", "longest"], default="bridge",
                   help="chain breaks (C-alpha > 4.2 Å apart): bridge them with a virtual link of the "
                        "observed length (default), refuse, or fold the longest unbroken segment")
    g.add_argument("--model", type=model_number, help="model number, 1-based (default 1)")
    g.add_argument("--residues", metavar="START-END",
                   help="fold only these residues (PDB numbering, inclusive), e.g. 5-60 or -5-60")
    g.add_argument("--regions", metavar="SPEC",
                   help='secondary-structure elements, e.g. "a1=9-18,a2=24-38" (PDB numbers); '
                        "default: the file's HELIX/SHEET records")
    g.add_argument("--preset", choices=["thesis"],
                   help="the thesis's own regions (1BDD, 1GB1) and its contact rule |i-j| >= 2")
    add_params(p, ("contacts",), preset=SELECTION_PRESET)


def add_run(p: argparse.ArgumentParser) -> None:
    """The run's options: --motion and every FoldParams field of the run, attraction and
    fine-control groups."""
    group(p, "run").add_argument(
        "--motion", choices=["continuous", "thesis"], default=None,
        help="continuous (default): no bead moves more than --bead-cap per step (superposed) and "
             "every step's whole motion is checked free of overlap, so the path is a motion the "
             "chain can make; thesis: the thesis's rule, which checks only the end of each step, "
             "and --fallback none (default with --preset thesis)")
    add_params(p, ("run", "attraction", "step", "escape", "unfolding", "model", "start"))


# what --motion thesis and --preset thesis change (the fields' help says so); --preset thesis
# in `fold` and `batch` also takes the thesis's contact rule (SELECTION_PRESET)
MOTION_THESIS = {"bead_cap": 0.0, "fallback": "none"}
SELECTION_PRESET = {"min_separation": 2}


def _thesis() -> dict:
    from ..protein.energetics import THESIS

    return {**THESIS, **MOTION_THESIS}


def group(p: argparse.ArgumentParser, key: str):
    """The parser's option group ``key`` (a FoldParams group of protein/params.GROUPS, or a
    command's own title), made on first use, so that options of one group share it."""
    from ..protein.params import GROUPS

    groups = p.__dict__.setdefault("_foldpath_groups", {})
    if key not in groups:
        groups[key] = p.add_argument_group(GROUPS.get(key, key))
    return groups[key]


def add_params(p: argparse.ArgumentParser, groups, preset: dict | None = None) -> None:
    """An option for every FoldParams field of ``groups``, derived from its declaration
    (protein/params.py): its name, type, choices, metavar and help with the field's default.
    Every option's own default is None (not given: the field's default, or a preset's)."""
    from dataclasses import fields

    from ..protein.params import FoldParams, option_name

    notes = {**_thesis(), **(preset or {})}
    for key in groups:  # the groups in the order given, whatever the fields' order
        group(p, key)
    for f in fields(FoldParams):
        m = f.metadata
        if m["group"] not in groups:
            continue
        kw = dict(dest=f.name, default=None, help=_help(f, notes).replace("%", "%%"))
        if f.type in (bool, "bool"):
            kw["action"] = "store_true"
        else:
            kw["type"] = m["type"] or _TYPES[str(f.type).split("[")[0]](m["choices"])
            if m["choices"] and not str(f.type).startswith("tuple"):
                kw["choices"] = m["choices"]
            if m["metavar"]:
                kw["metavar"] = m["metavar"]
        group(p, m["group"]).add_argument(option_name(f), **kw)


def _shown(v) -> str:
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, tuple):
        return ",".join(v)
    return f"{v:g}" if isinstance(v, float) else str(v)


def _help(f, notes: dict) -> str:
    extra = ""
    if f.name in notes and notes[f.name] != f.default:
        how = "--motion thesis or --preset thesis" if f.name in MOTION_THESIS else "--preset thesis"
        extra = f"; {_shown(notes[f.name])} with {how}"
    return f"{f.metadata['help']} (default {_shown(f.default)}{extra})"


def names_list(choices):
    def parse(text: str) -> tuple:
        names = tuple(t.strip() for t in text.split(",") if t.strip())
        bad = [n for n in names if n not in choices]
        if bad or not names:
            raise argparse.ArgumentTypeError(f"{text!r}: a comma-separated list of "
                                             f"{', '.join(choices)}")
        return names
    return parse


_TYPES = {"int": lambda choices: whole_number, "float": lambda choices: float,
          "str": lambda choices: str, "tuple": names_list}


def fold_params(args, preset_sep: bool, residues: int = 0):
    """FoldParams from the options: every option left out takes the field's default
    (FoldParams's, the same for `fold`, `batch` and `compare` and for chains of any length), or
    with --preset thesis the thesis's values (the attraction's, --motion thesis's and, with
    ``preset_sep``, its contact rule), with --motion thesis the thesis's step rule."""
    from dataclasses import fields

    from ..protein.params import FoldParams, option_name

    thesis = getattr(args, "preset", None) == "thesis"
    motion = getattr(args, "motion", None) or ("thesis" if thesis else "continuous")
    values = {}
    if thesis:  # the thesis's attraction; its motion only where --motion does not say otherwise
        from ..protein.energetics import THESIS

        values.update(THESIS)
        if preset_sep:
            values.update(SELECTION_PRESET)
    if motion == "thesis":
        values.update(MOTION_THESIS)
    given = {f.name: getattr(args, f.name) for f in fields(FoldParams)
             if getattr(args, f.name, None) is not None}
    if "bead_cap" in given and not given["bead_cap"] > 0:
        raise ParameterError("--bead-cap must be > 0 Å (use --motion thesis for the thesis's rule)")
    if motion == "thesis":
        given.pop("bead_cap", None)  # the thesis's rule has no cap
    try:
        return FoldParams(**{**values, **given})
    except ParameterError as e:  # the field's name as its option
        names = {f.name: option_name(f) for f in fields(FoldParams) if "_" in f.name}
        text = re.sub(r"\b(" + "|".join(names) + r")\b", lambda m: names[m.group(1)], str(e))
        raise ParameterError(text) from None


def load(args, what=None):
    from ..protein import apply_regions, load_chain, resolve

    path = resolve(what or args.structure)
    chain = load_chain(path, chain=args.chain, model=args.model, residues=args.residues,
                       gaps=getattr(args, "gaps", "bridge"))
    return apply_regions(chain, regions=args.regions, preset=args.preset)

class ProgressLine:
    """One progress line for a long fold, updated in place on a terminal.

    A fold's kernel runs a whole phase (the forward flow, or one phase of the reversed unfolding) in
    one numba call, so nothing is known about the step inside a phase until it ends. What the line
    shows is what Python knows: the phase that is running with the time spent on it (a ticker thread:
    the kernels release the GIL), and at the end of each phase what it reached (its steps, γ, RMSD).
    The line appears only after ``after`` seconds (short folds print nothing), only on a terminal
    (``stream.isatty()``), and is erased when the fold ends, so the output that follows is the same
    as without it.
    """

    def __init__(self, stream=None, enabled: bool = True, after: float = 3.0,
                 every: float = 1.0, width: int | None = None):
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(enabled and isatty is not None and isatty())
        self.after, self.every, self.width = after, every, width
        self.phase, self.last = "forward flow", ""
        self.shown = False
        self._t0 = self._tp = time.monotonic()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = None

    def __enter__(self) -> "ProgressLine":
        if self.enabled:
            self._thread = threading.Thread(target=self._tick, daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _tick(self) -> None:
        if self._stop.wait(self.after):
            return
        while True:
            self._draw()
            if self._stop.wait(self.every):
                return

    def _draw(self) -> None:
        with self._lock:
            now = time.monotonic()
            text = (f"foldpath: {self.phase}, {now - self._tp:.0f} s ({now - self._t0:.0f} s in "
                    f"all)" + (f" | {self.last}" if self.last else ""))
            cols = self.width or shutil.get_terminal_size((100, 24)).columns
            self.stream.write("\r" + text[:max(cols - 1, 20)] + "\x1b[K")
            self.stream.flush()
            self.shown = True

    def __call__(self, line: str) -> None:
        """The fold's ``progress`` hook: one line at the end of a phase (fold.py, reverse.py)."""
        if not self.enabled:
            return
        with self._lock:
            self.last = (line.split(";")[0].replace("unfolding phase", "phase")
                         .replace("forward flow ended", "forward flow").replace(" from the start", ""))
            if line.startswith("forward flow ended"):
                self.phase = "unfolding phase 1"
            elif line.startswith("unfolding phase"):
                n = int(line.split()[2]) + 1
                self.phase = f"unfolding phase {n}"
            self._tp = time.monotonic()
        if time.monotonic() - self._t0 >= self.after:
            self._draw()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        if self.shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self.shown = False
