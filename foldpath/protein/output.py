"""Files a fold writes, and its printed tables. Everything lands atomically: files are written
into a hidden temporary folder beside the target and moved into place at the end."""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..meta import versions
from .contacts import element_of, pretty, sse_label
from .fold import FoldResult
from .pdbtext import pdb_coordinate, pdb_coordinates

__all__ = ["atomic_dir", "check_folder_path", "check_replaceable", "written_kind", "summary_dict", "write_fold_files", "table_frame",
           "format_table", "fold_line", "format_seconds", "short_summary", "SHORT_ABOVE"]


FOLDER_MARKS = ("summary.json", "report.html")  # a folder holding one was written by foldpath
KINDS = {"fold": "a fold's results", "batch": "a batch's results", "report": "a report"}


def written_kind(folder: Path) -> str | None:
    """What foldpath wrote into ``folder``: "batch" (starts.csv or batch.json), "fold"
    (summary.json) or "report" (report.html); None for none of them."""
    if (folder / "starts.csv").exists() or (folder / "batch.json").exists():
        return "batch"
    if (folder / "summary.json").exists():
        return "fold"
    if (folder / "report.html").exists():
        return "report"
    return None


def check_folder_path(target: str | Path, beside: bool = False) -> None:
    """An error when the output folder ``target`` cannot be made or written: it, or the nearest
    of its parents that exists, is a file or a folder this process cannot write in (checked
    before a command's work, not after it). ``beside``: the folder is made next to ``target``
    and moved into place (a fold, a report), so an existing ``target``'s parent must take
    writes too; a batch only writes inside it."""
    target = Path(target)
    here = Path(os.path.abspath(target))
    for path in (here, *here.parents):
        if path.exists():
            if not path.is_dir():
                raise ParameterError("the output folder exists and is a file; give a new folder"
                                     if path == here else
                                     f"{path} is a file, not a folder; give another output folder",
                                     str(target))
            # written into (a batch) and beside (a fold's folder is moved into place)
            for folder in {path, here.parent} if path == here and beside else {path}:
                _check_writable(folder, target)
            return


def _check_writable(folder: Path, target) -> None:
    """An error unless a folder can be made in ``folder`` (tried: permission bits say nothing
    to root, nor of a read-only mount or an immutable folder)."""
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".foldpath-probe-", dir=folder))
    except OSError as e:
        raise ParameterError(f"cannot write in {folder} ({e.strerror or e}); give another "
                             "output folder", str(target))


def check_replaceable(target: str | Path, kind: str = "fold", inputs=()) -> None:
    """An error unless ``target`` is new, an empty folder or a folder foldpath wrote of the same
    ``kind`` ("fold" or "report"), and neither one of ``inputs`` (the folders a report reads, the
    files a fold reads) nor a folder holding one: an output folder is replaced whole, so ``--out`` must never name
    a file, a folder of the user's own (``--out .`` in a home folder), a batch's results or the
    results being read."""
    target = Path(target)
    here = Path(os.path.abspath(target))
    for folder in inputs:
        there = Path(os.path.abspath(folder))
        if here == there or here in there.parents:
            raise ParameterError(f"the output folder {'is' if here == there else 'holds'} an "
                                 f"input ({folder}) and would be replaced whole; give another "
                                 "folder", str(target))
    check_folder_path(target, beside=True)
    if not target.exists() or not any(target.iterdir()):
        return
    have = written_kind(target)
    if have is None:
        raise ParameterError("the output folder holds files foldpath did not write (no "
                             f"{' or '.join(FOLDER_MARKS)}) and would be replaced whole; give a "
                             "new or empty folder", str(target))
    if have != kind:
        raise ParameterError(f"the output folder holds {KINDS[have]}, which {KINDS[kind]} would "
                             "replace whole; give a new or empty folder", str(target))


@contextlib.contextmanager
def atomic_dir(target: str | Path, kind: str = "fold", inputs=()):
    """Yield a temporary folder; on success it replaces ``target``, on error it vanishes (and
    the folder it was to replace stays). ``target`` must pass :func:`check_replaceable` (with
    ``kind`` and ``inputs``), checked before anything is written."""
    check_replaceable(target, kind, inputs)
    target = Path(os.path.abspath(target))  # "." or "out/..": a name to put the folder beside
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes 0700; a results folder is an ordinary folder
    try:
        yield tmp
        old = None
        if target.exists():
            old = target.parent / f".{target.name}.old-{os.getpid()}"
            os.replace(target, old)
        try:
            os.replace(tmp, target)
        except BaseException:
            if old is not None:
                os.replace(old, target)
            raise
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _num(v):
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def summary_dict(res: FoldResult) -> dict:
    ch = res.chain
    run = res.run
    return {
        "pdb": ch.pdb_id,
        "source": ch.source,
        "chain": ch.chain_id,
        "model": ch.model,
        "residues": f"{ch.residue_ids[0]}-{ch.residue_ids[-1]}",
        "residue_ids": list(ch.residue_ids),
        "n_residues": ch.n_residues,
        "n_dof": ch.n_dof,
        "start": res.start_label,
        "status": run.status,
        "steps": run.steps,
        "work_steps": run.work_steps,
        "final_gamma_deg2": _num(run.final_gamma),
        "final_rmsd": round(res.final_rmsd, 4),
        "final_k": run.k_final,
        "final_Q": _num(run.series["Q"][-1]),
        "run_seconds": round(res.run_seconds, 6),
        "n_contacts": int(len(res.contacts)),
        "contacts_formed": int((run.first_step >= 0).sum()),
        "sequence": list(res.sequence),
        "sequence_pretty": [pretty(s) for s in res.sequence],
        "table": res.table_dict(),
        "elements": {s.name: [ch.residue_ids[s.start], ch.residue_ids[s.end]] for s in ch.sses},
        "elements_source": ch.sse_source,
        "escapes": run.escapes,
        "n_escapes": sum(e["accepted"] for e in run.escapes),
        "n_escape_attempts": len(run.escapes),
        "radius": res.radius,
        "frame_stride": res.frame_stride,
        "motion": _motion_summary(res),
        "breaks": [dict(after=b.left, before=b.right, length=round(b.length, 3), missing=b.missing,
                        kind=b.kind) for b in ch.breaks],
        "best_rmsd": round(res.best_rmsd, 4),
        "jam": res.jam,
        "route": res.route,
        "parameters": res.params.as_dict(),
        "seed": res.params.seed,
        "notes": list(res.notes),
        "versions": versions(),
    }


def _motion_summary(res: FoldResult) -> dict:
    """What the path guarantees, and the extremes measured along it."""
    s = res.run.series
    moves = s["max_move"][1:]
    clear = s["swept_clearance"][1:]
    cont = res.params.bead_cap > 0
    return {
        "rule": "continuous" if cont else "thesis",
        "bead_cap": res.params.bead_cap if cont else None,
        "max_bead_move": _num(np.nanmax(moves)) if len(moves) else None,
        "min_swept_clearance": _num(np.nanmin(clear)) if cont and len(clear) else None,
    }


def format_table(res: FoldResult, missing: str = "N/A") -> str:
    """The formation table in the layout of Table 4.1 (mean first-formation step)."""
    ch = res.chain
    labels = [sse_label(s, ch.residue_ids) for s in ch.sses]
    if not labels:
        return "(no secondary-structure elements: give --regions)"
    head = ["Names (Regions)"] + labels
    rows = []
    for a, lab in enumerate(labels):
        cells = [lab]
        for b in range(len(labels)):
            v = res.table[a, b]
            cells.append(missing if not math.isfinite(v) else f"{v:.1f}")
        rows.append(cells)
    widths = [max(len(r[c]) for r in [head] + rows) for c in range(len(head))]
    fmt = lambda r: "  ".join(x.ljust(widths[0]) if i == 0 else x.rjust(widths[i]) for i, x in enumerate(r))  # noqa: E731
    return "\n".join([fmt(head)] + [fmt(r) for r in rows])


def fold_line(res: FoldResult) -> str:
    esc = sum(e["accepted"] for e in res.run.escapes)
    extra = f", {esc} escape{'s' if esc != 1 else ''}" if res.run.escapes else ""
    return (
        f"{res.chain.pdb_id} chain {res.chain.chain_label}: {res.run.steps} steps, {res.run.status}"
        f"{extra}, final RMSD {res.final_rmsd:.2f} Å, γ {res.run.final_gamma:.3g} deg², "
        f"run {format_seconds(res.run_seconds)}"
    )


def format_seconds(seconds: float) -> str:
    """A run time: ``9.7 ms`` under a second, ``124.3 s`` from a second on."""
    return f"{seconds:.1f} s" if seconds >= 1 else f"{seconds * 1000:.1f} ms"


SHORT_ABOVE = 12  # `foldpath fold` prints the whole table only up to this many elements


def short_summary(summary: dict, out, ends: int = 6, width: int = 160) -> list[str]:
    """The terminal's summary of a fold with many elements (instead of the whole table and
    sequence): the counts, the first and last ``ends`` events of the sequence, and where the full
    table and sequence were written. ``summary`` is :func:`summary_dict`'s (or summary.json's);
    no line is wider than ``width``."""
    names = list(summary["elements"])
    kinds = {"a": 0, "b": 0}
    for n in names:
        kinds[n[:1]] = kinds.get(n[:1], 0) + 1
    table = summary["table"]
    pairs = [k for k in table if "-" in k]
    formed = sum(v is not None for k, v in table.items() if "-" in k)
    seq = list(summary["sequence_pretty"])
    lines = [f"Formation table: {len(names)} elements ({kinds.get('a', 0)} helices, "
             f"{kinds.get('b', 0)} strands), {formed} of {len(pairs)} element pairs with native "
             f"contacts formed; {summary['contacts_formed']} of {summary['n_contacts']} native "
             f"contacts formed",
             f"  full table: {out}/formation_table.csv (per contact: {out}/contacts.csv)"]
    if len(seq) <= 2 * ends:
        lines.append(_fit("Sequence: ", seq, width))
    else:
        lines.append(_fit(f"Sequence ({len(seq)} events), first {ends}: ", seq[:ends], width))
        lines.append(_fit(f"  ... last {ends}: ", seq[-ends:], width))
    lines.append(f"  full sequence: {out}/summary.json (\"sequence_pretty\"); --full prints "
                 "the whole table and sequence")
    return [line if len(line) <= width else line[:width - 3] + "..." for line in lines]


def _fit(head: str, items: list[str], width: int) -> str:
    text = head + ", ".join(items)
    return text if len(text) <= width else text[:width - 3] + "..."


def _write_csv_table(res: FoldResult, fh) -> None:
    ch = res.chain
    names = [s.name for s in ch.sses]
    fh.write("element,region," + ",".join(names) + "\n")
    for a, s in enumerate(ch.sses):
        cells = [
            "N/A" if not math.isfinite(res.table[a, b]) else f"{res.table[a, b]:.3f}"
            for b in range(len(names))
        ]
        fh.write(f"{s.name},{ch.residue_ids[s.start]}-{ch.residue_ids[s.end]}," + ",".join(cells) + "\n")


def _contact_elements(res: FoldResult) -> tuple[list, list]:
    """The element of each native contact's two residues ("" outside every element)."""
    ch = res.chain
    el = element_of(ch.n_residues, ch.sses)
    names = [s.name for s in ch.sses]
    of = lambda k: names[el[k]] if el[k] >= 0 else ""  # noqa: E731
    return [of(i) for i, _ in res.contacts], [of(j) for _, j in res.contacts]


def _write_contacts(res: FoldResult, fh) -> None:
    ch = res.chain
    fh.write("i,j,res_i,res_j,element_i,element_j,native_distance,first_step\n")
    for (i, j), ei, ej, d, f in zip(res.contacts, *_contact_elements(res), res.native_distance,
                                    res.run.first_step):
        fs = "" if f < 0 else str(int(f))
        fh.write(f"{i + 1},{j + 1},{ch.residue_ids[i]},{ch.residue_ids[j]},{ei},{ej},{d:.3f},{fs}\n")


def _escapes_kept(res: FoldResult) -> dict:
    """{step: strategy} of the escapes kept on the path."""
    return {e["step"]: e["strategy"] for e in res.run.escapes if e["accepted"]}


def _write_series(res: FoldResult, fh) -> None:
    s = res.run.series
    started = _escapes_kept(res)
    fh.write("step,gamma,log_beta,log_phi_hat,phi_check,k,Q,halvings,max_move,"
             "swept_clearance,escape\n")
    for t in range(len(s["gamma"])):
        fh.write(
            f"{t},{_g(s['gamma'][t])},{_g(s['log_beta'][t])},{_g(s['log_phi_hat'][t])},"
            f"{_g(s['phi_check'][t])},{_g(s['k'][t])},{s['Q'][t]:.6f},{int(s['halvings'][t])},"
            f"{_cell(s['max_move'][t])},{_cell(s['swept_clearance'][t])},{started.get(t, '')}\n"
        )


def _g(v: float) -> str:
    """A series value; empty where the path does not define it (a reversed unfolding's γ between
    stored frames, its log φ̂: reverse.py)."""
    return "" if math.isnan(v) else f"{v:.10g}"


def _cell(v: float) -> str:
    return "" if not math.isfinite(v) else f"{v:.6g}"


def _helix_records(ch) -> str:
    """HELIX records (class 1) of the chain's helices, so that the loader finds them again."""
    out = []
    for n, s in enumerate((s for s in ch.sses if s.kind == "helix"), start=1):
        a, b = ch.residue_ids[s.start], ch.residue_ids[s.end]
        out.append(f"HELIX  {n:3d} {n:3d} {ch.residue_names[s.start]:>3s} {ch.chain_id[:1]} {int(a):4d}  "
                   f"{ch.residue_names[s.end]:>3s} {ch.chain_id[:1]} {int(b):4d}  1"
                   f"{'':30s} {len(s):5d}\n")
    return "".join(out)


def write_chain_pdb(ch, path: str | Path) -> None:
    """One C-alpha model of ``ch`` with HELIX records for its helices (synthetic natives)."""
    _write_models(Path(path), ch, [ch.coords], [0], f"{ch.source.upper()}, C-ALPHA", _helix_records(ch))


MODELS_AT_ONCE = 64  # models formatted together by _write_models: ~6 MB of text at 1000 residues


ATOM_TAIL = "  1.00  0.00           C\n"  # an ATOM line after its coordinates


def _rkey_text(rid: str) -> tuple[str, str]:
    """A residue ID's number and insertion code as text: "52A" → ("52", "A"), "53?" → ("53",
    "?"), "7" → ("7", " ") (the loader's IDs: a number and at most one character, not a digit)."""
    m = re.fullmatch(r"(-?\d+)(\D?)", rid)
    return (m.group(1), m.group(2) or " ") if m else (rid, " ")


def _atom_layout(ch) -> tuple[np.ndarray | None, int, list]:
    """Each C-alpha's ATOM line as bytes with blank coordinates, (p, line length) uint8 (None
    when the lines' heads differ in length), where its coordinates start, and the lines' heads
    (up to the coordinates) for :func:`_write_chunk`'s plain formatting."""
    heads = []
    for i, (rid, name) in enumerate(zip(ch.residue_ids, ch.residue_names)):
        num, icode = _rkey_text(rid)
        heads.append(f"ATOM  {(i + 1) % 100000:5d}  CA  {name[:3]:>3s} {ch.chain_id[:1]}"
                     f"{int(num) % 10000:4d}{icode[:1]}   ")
    lines = [(h + " " * 24 + ATOM_TAIL).encode() for h in heads]
    w = len(heads[0].encode())
    if len({len(line) for line in lines}) != 1:
        return None, w, heads
    return np.frombuffer(b"".join(lines), dtype=np.uint8).reshape(len(lines), -1), w, heads


def _write_models(path: Path, ch, models, steps, remark: str, header: str = "") -> None:
    """A multi-model C-alpha PDB of ``models`` (an iterable of (p, 3) arrays, Å) at ``steps``.

    The models are laid out MODELS_AT_ONCE at a time as columns of bytes (the same text as
    :func:`pdb_coordinate` formatting each value, about twice as fast), so only that many are
    held at once."""
    layout = _atom_layout(ch)
    with open(path, "wb") as fh:
        fh.write(f"REMARK   1 {remark}\n{header}".encode())
        m = 0
        chunk, chunk_steps = [], []
        for x, step in zip(models, steps):
            chunk.append(np.asarray(x, dtype=float))
            chunk_steps.append(int(step))
            if len(chunk) == MODELS_AT_ONCE:
                m = _write_chunk(fh, layout, chunk, chunk_steps, m)
                chunk, chunk_steps = [], []
        if chunk:
            _write_chunk(fh, layout, chunk, chunk_steps, m)
        fh.write(b"END\n")


def _write_chunk(fh, layout, chunk, steps, m) -> int:
    """Write models m + 1 … m + len(chunk); returns the last model number. Coordinates as
    :func:`pdb_coordinate` writes them; ATOM heads of unequal length, or a coordinate that does
    not fit eight characters or is not finite, take the plain formatting, value by value."""
    rows, w, heads = layout
    coords = np.stack(chunk)
    digits = pdb_coordinates(coords) if rows is not None else None
    if digits is None:
        texts = ["".join(h + pdb_coordinate(a) + pdb_coordinate(b) + pdb_coordinate(c) + ATOM_TAIL
                         for h, (a, b, c) in zip(heads, x.tolist())).encode()
                 for x in coords]
    else:
        block = np.empty((len(coords),) + rows.shape, dtype=np.uint8)
        block[:] = rows
        block[:, :, w:w + 24] = digits.reshape(coords.shape[:2] + (24,))
        texts = [b.tobytes() for b in block]
    for text, step in zip(texts, steps):
        m += 1
        fh.write(f"MODEL     {m:4d}\nREMARK   2 STEP {step}\n".encode())
        fh.write(text)
        fh.write(b"TER\nENDMDL\n")
    return m


def write_trajectory_pdb(res: FoldResult, path: Path) -> None:
    """Multi-model C-alpha PDB, each frame superposed on the native (PyMOL, VMD, MDAnalysis)."""
    ch = res.chain
    _write_models(path, ch, res.frames_superposed(), res.run.frame_steps,
                  f"FOLDPATH TRAJECTORY {ch.pdb_id} CHAIN {ch.chain_id}, C-ALPHA ONLY")


def _profile(res: FoldResult):
    from .contacts import formation_profile

    return formation_profile(res.chain.n_residues, res.contacts, res.run.first_step,
                             res.run.series["Q"])


def _write_profile(res: FoldResult, fh) -> None:
    ch = res.chain
    frac, n, t_star = _profile(res)
    fh.write(f"# fraction of each residue's native contacts formed when Q first reaches 0.5 "
             f"(step {t_star})\n")
    fh.write("index,residue,name,n_contacts,fraction\n")
    for i in range(ch.n_residues):
        v = "" if not np.isfinite(frac[i]) else f"{frac[i]:.6f}"
        fh.write(f"{i + 1},{ch.residue_ids[i]},{ch.residue_names[i]},{n[i]},{v}\n")


TABLE_FILES = {
    "formation_table.csv": _write_csv_table,
    "contacts.csv": _write_contacts,
    "series.csv": _write_series,
    "profile.csv": _write_profile,
}


def _text_column(values) -> np.ndarray:
    """A text column as the reader gives it (io.TEXT_COLUMNS): "" is NaN."""
    return np.array([v if v != "" else np.nan for v in values], dtype=object)


def _finite(v) -> np.ndarray:
    """A numeric column whose non-finite values the file leaves empty: NaN."""
    v = np.array(v, dtype=float)
    v[~np.isfinite(v)] = np.nan
    return v


def _frame_table(res: FoldResult) -> dict:
    ch = res.chain
    cols = {"element": _text_column([s.name for s in ch.sses]),
            "region": _text_column([f"{ch.residue_ids[s.start]}-{ch.residue_ids[s.end]}"
                                    for s in ch.sses])}
    for b, s in enumerate(ch.sses):
        cols[s.name] = np.round(_finite(res.table[:, b]), 3)
    return cols


def _frame_contacts(res: FoldResult) -> dict:
    ch, c = res.chain, np.asarray(res.contacts, dtype=np.int64).reshape(-1, 2)
    ei, ej = _contact_elements(res)
    first = np.array(res.run.first_step, dtype=float)
    first[first < 0] = np.nan
    return {"i": c[:, 0] + 1, "j": c[:, 1] + 1,
            "res_i": _text_column([ch.residue_ids[i] for i in c[:, 0]]),
            "res_j": _text_column([ch.residue_ids[j] for j in c[:, 1]]),
            "element_i": _text_column(ei), "element_j": _text_column(ej),
            "native_distance": np.round(np.array(res.native_distance, dtype=float), 3),
            "first_step": first}


def _frame_series(res: FoldResult) -> dict:
    s = res.run.series
    steps = len(s["gamma"])
    started = _escapes_kept(res)
    cols = {"step": np.arange(steps, dtype=np.int64)}
    for name in ("gamma", "log_beta", "log_phi_hat", "phi_check", "k"):
        cols[name] = np.array(s[name], dtype=float)
    cols["Q"] = np.round(np.array(s["Q"], dtype=float), 6)
    cols["halvings"] = np.array(s["halvings"]).astype(np.int64)
    cols["max_move"], cols["swept_clearance"] = _finite(s["max_move"]), _finite(s["swept_clearance"])
    cols["escape"] = _text_column([started.get(t, "") for t in range(steps)])
    return cols


def _frame_profile(res: FoldResult) -> dict:
    ch = res.chain
    frac, n, _ = _profile(res)
    return {"index": np.arange(1, ch.n_residues + 1, dtype=np.int64),
            "residue": _text_column(ch.residue_ids), "name": _text_column(ch.residue_names),
            "n_contacts": np.asarray(n, dtype=np.int64), "fraction": np.round(_finite(frac), 6)}


# the columns of each table that hold text (IDs, names) and whole numbers; every other column
# holds floats (empty: NaN, e.g. first_step of a contact that never formed)
TEXT_COLUMNS = {"formation_table.csv": ("element", "region"),
                "contacts.csv": ("res_i", "res_j", "element_i", "element_j"),
                "series.csv": ("escape",), "profile.csv": ("residue", "name")}
INT_COLUMNS = {"formation_table.csv": (), "contacts.csv": ("i", "j"),
               "series.csv": ("step", "halvings"), "profile.csv": ("index", "n_contacts")}


def typed(frame, name: str):
    """Table ``name`` in its column types, the same whether built from a fold or read from its
    file (and with pandas 2 or 3): text as object (NaN where empty), whole numbers as int64,
    the rest as float64; a formation table indexed by element."""
    text, whole = TEXT_COLUMNS[name], INT_COLUMNS[name]
    frame = frame.astype({c: (object if c in text else "int64" if c in whole else float)
                          for c in frame.columns})
    return frame.set_index("element") if name == "formation_table.csv" else frame


TABLE_FRAMES = {
    "formation_table.csv": _frame_table,
    "contacts.csv": _frame_contacts,
    "series.csv": _frame_series,
    "profile.csv": _frame_profile,
}


def table_frame(res: FoldResult, name: str):
    """One of a fold folder's tables as a DataFrame, built from the fold in memory: the columns
    and types :func:`~foldpath.protein.io.read_fold_frame` reads the file back as, and the
    values the file holds: those it writes with fixed decimals rounded to them (so that, e.g., a
    correlation with Φ-values is the same on a fold and on its folder read back), the others at
    full precision (the file keeps 6 or 10 significant digits)."""
    import pandas as pd

    return typed(pd.DataFrame(TABLE_FRAMES[name](res)), name)


def write_fold_files(res: FoldResult, out_dir: str | Path, extra=None) -> Path:
    """Write summary.json, formation_table.csv, contacts.csv, series.csv, profile.csv, trajectory.pdb,
    native.pdb. ``extra(res, folder)``, if given, writes more files (e.g. the figures) into the
    folder before it is moved into place, so the folder appears whole or not at all."""
    out_dir = Path(out_dir)
    with atomic_dir(out_dir) as tmp:
        ch = res.chain
        _write_models(tmp / "native.pdb", ch, [ch.coords], [0], f"NATIVE {ch.pdb_id} CHAIN {ch.chain_id}, C-ALPHA")
        (tmp / "summary.json").write_text(json.dumps(summary_dict(res), indent=2) + "\n")
        for name, writer in TABLE_FILES.items():
            with open(tmp / name, "w") as fh:
                writer(res, fh)
        write_trajectory_pdb(res, tmp / "trajectory.pdb")
        if extra is not None:
            extra(res, tmp)
    return out_dir
