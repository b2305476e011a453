"""Result folders on disk: the one place that knows their layout.

A fold folder (``foldpath fold``): summary.json, formation_table.csv, contacts.csv, series.csv,
profile.csv, trajectory.pdb (every stored frame, superposed on the native, STEP remarks),
native.pdb. A batch folder (``foldpath batch``): starts.csv (one row per start), batch.json,
sequences.csv, formation_table.csv, profile.csv, summary.json, gamma_hist.png. The writers of the
tables' text live in ``output`` (a fold) and ``stats`` (a batch); everything that reads a folder
back reads it through here.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
from pathlib import Path

import numpy as np

from ..errors import ParameterError

__all__ = ["FOLD_TABLES", "folder_kind", "reading", "read_models", "read_summary",
           "read_fold_frame", "read_fold_frames",
           "read_fold_arrays", "read_starts", "read_batch_identity", "read_profile", "write_fold"]

FOLD_TABLES = ("formation_table.csv", "contacts.csv", "series.csv", "profile.csv")


@contextlib.contextmanager
def reading(*folders):
    """Read result folders: a file that is there but damaged (truncated, empty, not what
    foldpath writes) becomes one ParameterError naming the folders, not a traceback from the
    parser that met it."""
    try:
        yield
    except (ValueError, KeyError, IndexError, AttributeError, TypeError) as e:
        # ValueError covers json's and pandas' parse errors and a text that is not a number
        why = " ".join(str(e).split())  # the parser's message on one line
        raise ParameterError(f"a file is damaged or not as foldpath writes it ({type(e).__name__}: "
                             f"{why})", ", ".join(str(f) for f in folders)) from e


def folder_kind(folder: Path) -> str:
    """"fold" or "batch"; an error for anything else."""
    folder = Path(folder)
    if (folder / "starts.csv").exists():
        return "batch"
    if (folder / "summary.json").exists() and (folder / "trajectory.pdb").exists():
        return "fold"
    raise ParameterError("neither a fold nor a batch folder (no summary.json/trajectory.pdb or "
                         "starts.csv)", str(folder))


def read_models(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """C-alpha coordinates (F, p, 3) of every model of a foldpath PDB, and each STEP remark."""
    models, steps, cur, step = [], [], [], 0
    for line in Path(path).read_text().splitlines():
        if line.startswith("REMARK   2 STEP"):
            step = int(line.split()[-1])
        elif line.startswith(("ATOM  ", "HETATM")) and line[12:16].strip() == "CA":
            cur.append((float(line[30:38]), float(line[38:46]), float(line[46:54])))
        elif line.startswith("ENDMDL"):
            models.append(cur)
            steps.append(step)
            cur = []
    if cur:
        models.append(cur)
        steps.append(step)
    return np.array(models, dtype=float), np.array(steps, dtype=int)


def read_summary(folder: Path) -> dict:
    f = Path(folder) / "summary.json"
    if not f.exists():
        raise ParameterError("not a foldpath result folder (no summary.json)", str(folder))
    return json.loads(f.read_text())


def read_fold_frame(folder: Path, name: str):
    """One of a fold folder's tables as a DataFrame, in the column types of ``output.typed``
    (text, whole numbers, floats; empty cells and N/A are NaN). ``output.table_frame`` builds
    the same frame from a fold in memory."""
    import pandas as pd

    from .output import TEXT_COLUMNS, typed

    frame = pd.read_csv(Path(folder) / name, keep_default_na=False, na_values=["", "N/A"],
                        comment="#", dtype={c: str for c in TEXT_COLUMNS[name]})
    return typed(frame, name)


def read_fold_frames(folder: Path) -> dict:
    """{file name: DataFrame} of a fold folder's tables (:func:`read_fold_frame`)."""
    return {name: read_fold_frame(folder, name) for name in FOLD_TABLES}


def read_fold_arrays(folder: Path) -> dict:
    """What the figures need from a fold folder: native (p, 3), frames (F, p, 3), frame_steps,
    sses [(name, start, end) 0-based], series {column: array}, contacts (c, 2) 0-based,
    first_step (c,), cutoff (Å), title."""
    folder = Path(folder)
    summary = read_summary(folder)
    frames, steps = read_models(folder / "trajectory.pdb")
    native, _ = read_models(folder / "native.pdb")
    ids = summary.get("residue_ids")
    sses = [(name, ids.index(a), ids.index(b)) for name, (a, b) in summary["elements"].items()]
    with open(folder / "series.csv") as fh:
        rows = list(csv.DictReader(fh))
    if any(None in r.values() for r in rows):  # csv gives None for the fields a row lacks
        raise ValueError("series.csv: a row has fewer fields than its header (truncated)")
    series = {key: np.array([float(r[key]) if r[key] else np.nan for r in rows])  # empty: NaN
              for key in ("gamma", "log_beta", "log_phi_hat", "phi_check", "k", "Q")}
    con, first = [], []
    with open(folder / "contacts.csv") as fh:
        for r in csv.DictReader(fh):
            con.append((int(r["i"]) - 1, int(r["j"]) - 1))
            first.append(int(r["first_step"]) if r["first_step"] else -1)
    return dict(native=native[0], frames=frames, frame_steps=steps, sses=sses, series=series,
                contacts=np.array(con, dtype=int).reshape(-1, 2), first_step=np.array(first),
                cutoff=summary["parameters"]["cutoff"],
                title=f"{summary['pdb']} chain {summary['chain']}")


def read_starts(out: Path):
    """starts.csv of a batch folder as a DataFrame (one row per start)."""
    import pandas as pd

    f = Path(out) / "starts.csv"
    if not f.exists():
        raise ParameterError("no starts.csv here: not a batch folder", str(out))
    text = f.read_bytes().decode("utf-8", errors="replace")
    if text and not text.endswith("\n"):
        # each start is appended as one whole row: a last line without its end is a row being
        # written (a running batch) or torn by a kill, which a resume drops; a finished batch
        # (summary.json) has none
        if (Path(out) / "summary.json").exists():
            raise ParameterError("starts.csv ends inside a row (a damaged or truncated file)",
                                 str(out))
        text = text[:text.rfind("\n") + 1]
    df = pd.read_csv(io.StringIO(text), dtype={"sequence": str, "reason": str, "first_steps": str},
                     keep_default_na=False,
                     na_values={c: [""] for c in ("start_gamma", "final_rmsd", "steps")})
    if "status" not in df.columns:
        raise ParameterError("starts.csv has no status column: not as foldpath writes it", str(out))
    short = df["status"].isna() | (df["status"].astype(str).str.strip() == "")
    if short.any():  # a whole row without a status: not as foldpath writes it
        raise ParameterError(f"starts.csv row {int(short.to_numpy().nonzero()[0][0]) + 1} of "
                             f"{len(df)} is incomplete (a damaged or truncated file)", str(out))
    return df


def read_batch_identity(folder) -> dict:
    """batch.json of a batch folder (what fixes its starts) and its number of starts."""
    if folder is None or not (Path(folder) / "batch.json").exists():
        raise ParameterError("no batch.json here: a batch folder is needed to fold a start again",
                             str(folder))
    ident = json.loads((Path(folder) / "batch.json").read_text())
    ident.setdefault("starts", len(read_starts(folder)))
    return ident


def read_profile(path: Path) -> dict:
    """profile.csv of a fold or batch folder as arrays (residue, fraction, std or None)."""
    with open(path) as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    val = lambda r, k: float(r[k]) if r.get(k) else np.nan  # noqa: E731
    out = {"residue": [r["residue"] for r in rows], "fraction": np.array([val(r, "fraction") for r in rows])}
    out["std"] = np.array([val(r, "std") for r in rows]) if rows and "std" in rows[0] else None
    return out


def write_fold(res, out_dir, extra=None) -> Path:
    """Write a fold folder (see the module docstring); ``extra(res, folder)``, if given, writes
    more files (e.g. the figures) before the folder is moved into place, so it appears whole or
    not at all."""
    from .output import write_fold_files

    return write_fold_files(res, out_dir, extra)
