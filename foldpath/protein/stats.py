"""Batch statistics from ``starts.csv``: sequence frequencies (Tables 4.3, 4.4), per-element
mean ± std formation times, the profile over starts and ``summary.json`` (the start-γ histogram,
Fig. 4.9, is drawn by ``foldpath.plot``).
``foldpath stats DIR`` re-prints them from the files without recomputing any fold."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import ParameterError
from ..files import exclusive_beside
from .contacts import pretty
from .io import read_starts

__all__ = ["write_stats", "load_stats", "format_sequences", "format_sequence_table", "start_first_steps", "profile_over_starts",
           "sequence_table", "element_times",
           "read_starts"]


def _atomic_write(path: Path, text: str) -> None:
    with exclusive_beside(path) as tmp:
        tmp.write_text(text)


def sequence_counts(df):
    ok = df[df["status"] == "converged"]
    counts = ok["sequence"].value_counts()
    total = int(counts.sum())
    rows = [(seq, int(n), 100.0 * n / total if total else 0.0) for seq, n in counts.items()]
    rows.sort(key=lambda r: (-r[1], r[0]))
    return rows, total


def sequence_table(df):
    """DataFrame of the distinct formation sequences over the converged starts of a batch's
    starts (``read_starts``): sequence (space-separated), count, percentage; most frequent
    first, ties by sequence."""
    import pandas as pd

    rows, _ = sequence_counts(df)
    return pd.DataFrame(rows, columns=["sequence", "count", "percentage"])


def element_times(df):
    """DataFrame per element and element pair: mean and sample std of its mean formation time
    over the converged starts that form it, and their number (``n_starts``)."""
    import numpy as np
    import pandas as pd

    ok = df[df["status"] == "converged"]
    rows = []
    for col in [c for c in df.columns if c.startswith("t_")]:
        v = ok[col].replace("", np.nan).astype(float).dropna()
        rows.append((col[2:], v.mean() if len(v) else np.nan,
                     v.std(ddof=1) if len(v) > 1 else np.nan, len(v)))
    return pd.DataFrame(rows, columns=["element", "mean", "std", "n_starts"])


def format_sequences(rows, total: int) -> str:
    if not rows:
        return "(no converged start)"
    names = [", ".join(pretty(s) for s in seq.split()) for seq, _, _ in rows]
    w = max(len("Sequence"), *(len(n) for n in names))
    out = [f"{'Sequence'.ljust(w)}  {'Count':>5s}  {'Percentage':>10s}"]
    for name, (_, n, pct) in zip(names, rows):
        out.append(f"{name.ljust(w)}  {n:5d}  {pct:10.1f}")
    out.append(f"({total} converged starts)")
    return "\n".join(out)


def start_first_steps(df, n_contacts: int) -> list:
    """(start, q50_step, first-formation steps (c,)) of every converged start that recorded them.

    A row whose ``first_steps`` does not hold ``n_contacts`` values was made with other
    contacts and is an error."""
    import numpy as np

    if "first_steps" not in df.columns:
        return []
    out = []
    for _, r in df[df["status"] == "converged"].iterrows():
        v = np.array(str(r["first_steps"]).split(), dtype=np.int64)
        if len(v) != n_contacts:
            raise ParameterError(f"start {r['start']} records {len(v)} contacts, expected {n_contacts}")
        out.append((int(r["start"]), int(r["q50_step"]), v))
    return out


def profile_over_starts(p: int, contacts, per_start) -> tuple:
    """Per residue: mean and sample std over starts of the formation profile at Q = 0.5
    (``contacts.profile_at``), its native contacts, and the number of starts."""
    import numpy as np

    from .contacts import profile_at

    import warnings

    contacts = np.asarray(contacts).reshape(-1, 2)
    _, n = profile_at(p, contacts, np.full(len(contacts), -1), -1)
    if not per_start:
        return np.full(p, np.nan), np.full(p, np.nan), n, 0
    fr = np.array([profile_at(p, contacts, first, t_star)[0] for _, t_star, first in per_start])
    with warnings.catch_warnings():  # a residue without contacts is NaN in every start
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(fr, axis=0)
        std = np.nanstd(fr, axis=0, ddof=1) if len(fr) > 1 else np.full(p, np.nan)
    return mean, std, n, len(fr)


def _write_profile(out: Path, df, reference) -> None:
    import numpy as np

    ch = reference.chain
    per_start = start_first_steps(df, len(reference.contacts))
    mean, std, n, k = profile_over_starts(ch.n_residues, reference.contacts, per_start)
    f = lambda v: "" if not np.isfinite(v) else f"{v:.6f}"  # noqa: E731
    lines = [f"# mean over {k} converged starts of the fraction of each residue's native contacts "
             "formed when Q first reaches 0.5\n", "index,residue,name,n_contacts,fraction,std,n_starts\n"]
    lines += [f"{i + 1},{ch.residue_ids[i]},{ch.residue_names[i]},{n[i]},{f(mean[i])},{f(std[i])},{k}\n"
              for i in range(ch.n_residues)]
    _atomic_write(out / "profile.csv", "".join(lines))


def write_stats(out: Path, chain=None, ident=None, reference=None) -> dict:
    import numpy as np

    out = Path(out)
    df = read_starts(out)
    seqs = sequence_table(df)
    _atomic_write(out / "sequences.csv", "sequence,sequence_pretty,count,percentage\n" + "".join(
        f"{r.sequence},\"{', '.join(pretty(s) for s in r.sequence.split())}\",{r.count},{r.percentage:.2f}\n"
        for r in seqs.itertuples()))
    f3 = lambda v: f"{v:.3f}" if np.isfinite(v) else ""  # noqa: E731
    _atomic_write(out / "formation_table.csv", "element,mean,std,n_starts\n" + "".join(
        f"{r.element},{f3(r.mean)},{f3(r.std)},{r.n_starts}\n" for r in element_times(df).itertuples()))
    if reference is not None:
        _write_profile(out, df, reference)
    ident = ident or json.loads((out / "batch.json").read_text())
    from ..meta import versions

    escaped = df["n_escapes"].replace("", np.nan).astype(float)
    summary = {
        "batch": ident,
        "n_starts": int(len(df)),
        "status_counts": {k: int(v) for k, v in df["status"].value_counts().items()},
        "fraction_needing_escapes": float((escaped > 0).mean()) if len(df) else 0.0,
        "sequences": [{"sequence": r.sequence.split(), "count": int(r.count), "percentage": round(r.percentage, 2)}
                      for r in seqs.itertuples()],
        "start_gamma_mean": float(df["start_gamma"].astype(float).mean()),
        "versions": versions(),
    }
    if reference is not None:
        summary["extended_start_sequence"] = list(reference.sequence)
        summary["extended_start_steps"] = reference.steps
    _atomic_write(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def load_stats(out: str | Path):
    """(sequence table, summary) of a finished (or partial) batch folder: the DataFrame of
    ``sequence_table`` and summary.json as a dict (empty while the batch is running). Print the
    table with ``format_sequence_table``."""
    out = Path(out)
    if not out.is_dir():
        raise ParameterError("not a folder", str(out))
    df = read_starts(out)
    summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
    return sequence_table(df), summary


def format_sequence_table(table) -> str:
    """The printed form of a ``sequence_table`` (element names spelled out, with the total)."""
    rows = list(table[["sequence", "count", "percentage"]].itertuples(index=False, name=None))
    return format_sequences(rows, int(table["count"].sum()))
