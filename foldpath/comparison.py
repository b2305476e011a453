"""The comparative study of Table 4.5: our formation sequences beside the thesis's APF and PRM
sequences, with an agreement score.

Agreement: Kendall's τ-b between the two orders over the items (elements and element pairs) that
both sequences contain. Items present in only one sequence are left out (and counted in the
``common`` column); items the thesis lists as ties (the PRM column of 1SHG) are tied ranks, which
τ-b discounts. With fewer than two common items τ is undefined (empty).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["thesis_table", "kendall_agreement", "CompareRow", "compare_proteins", "write_compare"]


def thesis_table() -> dict:
    from .protein.shipped import data_dir

    rows = {}
    with open(data_dir() / "thesis_table_4_5.csv") as fh:
        for r in csv.DictReader(line for line in fh if not line.startswith("#")):
            rows[r["pdb"]] = r
    return rows


def parse_order(text: str) -> list[list[str]]:
    """"a1; b3-b4|b1-b2" → [["a1"], ["b3-b4", "b1-b2"]] (rank groups)."""
    return [[x.strip() for x in g.split("|") if x.strip()] for g in text.split(";") if g.strip()]


def kendall_agreement(ours: list[str], theirs: list[list[str]]) -> tuple[float, int]:
    """(τ-b over common items, number of common items); τ is NaN with fewer than 2."""
    from scipy.stats import kendalltau

    rank_theirs = {item: r for r, group in enumerate(theirs) for item in group}
    common = [x for x in ours if x in rank_theirs]
    if len(common) < 2:
        return math.nan, len(common)
    a = [ours.index(x) for x in common]
    b = [rank_theirs[x] for x in common]
    if len(set(b)) < 2:
        return math.nan, len(common)
    tau = kendalltau(a, b).statistic
    return float(tau), len(common)


@dataclass
class CompareRow:
    pdb: str
    p: int
    dof: int
    sequence: list
    status: str
    rmsd: float
    route: str = ""  # how the extended start's pathway was made: FoldResult.route["kind"]
    majority: list | None = None
    majority_pct: float | None = None
    thesis_apf: str = ""
    thesis_prm: str = ""
    experiment: str = ""
    tau_apf: float = math.nan
    common_apf: int = 0
    tau_prm: float = math.nan
    common_prm: int = 0
    exp_score: float = math.nan  # agreement with experiment (foldpath.protein.experiments)
    exp_pairs: int = 0
    exp_units: str = ""  # unit=stage:time, …
    exp_local: float = math.nan  # the local-first predictor on the same pairs
    exp_size: float = math.nan  # the size-first predictor on the same pairs
    exp_burial: float = math.nan  # the burial-first predictor on the same pairs
    exp_energy: float = math.nan  # the energy-first predictor on the same pairs
    exp_segments: float = math.nan  # the two-segment model on the same pairs
    exp_starts: int = 0  # converged perturbed starts scored
    exp_starts_forward: int = 0  # of them, those whose pathway is the route's, not the fallback's
    exp_score_starts: float = math.nan  # mean agreement over them
    exp_ci: tuple = (math.nan, math.nan)  # its 95 % percentile bootstrap interval
    exp_units_starts: str = ""  # unit=stage:mean time over starts, …
    exp_start_scores: object = None  # per-start scores (for the pooled interval)
    note: str = ""
    steps: int = 0  # steps of the extended start's path


def compare_proteins(targets, params, starts: int = 0, out: Path | None = None, workers=None,
                     progress=False, log=None, units=None):
    """Fold every target (path or ID, or (path or ID, chain)) from the extended start (and, with
    ``starts``, a batch). With ``units`` (``read_experiments``), each protein's units are timed on
    its path and its agreement with experiment scored (``exp_score`` over ``exp_pairs``)."""
    from .errors import FoldpathError
    from .protein import fold, load_chain, resolve
    from .protein.batch import BatchSpec, run_batch
    from .protein.io import read_starts
    from .protein.stats import sequence_counts
    from .protein.structure import output_name

    table = thesis_table()
    rows = []
    for t in targets:
        t, chain_id = t if isinstance(t, tuple) else (t, None)
        try:
            chain = load_chain(resolve(t), chain=chain_id)
        except FoldpathError as e:
            rows.append(CompareRow(pdb=str(t), p=0, dof=0, sequence=[], status="unavailable",
                                   rmsd=math.nan, note=str(e)))
            if log:
                log(f"{t}: skipped ({e})")
            continue
        res = fold(chain, params)
        row = CompareRow(pdb=output_name(chain, [r.pdb for r in rows]), p=chain.n_residues,
                         dof=chain.n_dof, sequence=list(res.sequence), status=res.status, rmsd=res.final_rmsd,
                         route=res.route["kind"], steps=res.run.steps)
        if log:
            for note in res.notes:
                log(f"{row.pdb}: note: {note}")
        mine = None
        if units is not None:
            mine = [u for u in units if _names_structure(u.pdb, t, chain.pdb_id)
                    and u.chain in ("", chain.chain_id)]
            _score(row, res, mine)
            if log:
                for line in _unscored(chain, res, mine, row.pdb):
                    log(line)
        if starts and out is not None:
            from .plot import write_batch_figures

            bdir = run_batch(chain, BatchSpec(starts=starts, params=params), out / f"{row.pdb}-batch",
                             workers=workers, progress=progress, figures=write_batch_figures)
            df = read_starts(bdir)
            failed = df[df["status"] == "error"] if "status" in df.columns else df.iloc[:0]
            if log and len(failed):
                why = failed["reason"].iloc[0] if "reason" in failed.columns else "no reason kept"
                log(f"{row.pdb}: {len(failed)} of {len(df)} starts ended in an error (first: "
                    f"{why}); see {bdir / 'starts.csv'}")
            seqs, total = sequence_counts(df)
            if seqs:
                row.majority, row.majority_pct = seqs[0][0].split(), round(seqs[0][2], 1)
            if mine is not None:
                _score_starts(row, res, df, mine)
        ref = table.get(chain.pdb_id)
        if ref:
            row.thesis_apf, row.thesis_prm, row.experiment = ref["apf"], ref["prm"], ref["experiment"]
            row.tau_apf, row.common_apf = kendall_agreement(row.sequence, parse_order(ref["apf"]))
            row.tau_prm, row.common_prm = kendall_agreement(row.sequence, parse_order(ref["prm"]))
        else:
            row.note = "not in Table 4.5"
        rows.append(row)
    return rows


def _score(row, res, units) -> None:
    from .protein.experiments import BASELINES, agreement, baseline_times, same_pairs, unit_times

    ids = res.chain.residue_ids
    times = unit_times(ids, res.contacts, res.run.first_step, units)
    row.exp_score, row.exp_pairs = agreement(units, times)
    for kind in BASELINES:  # each on the pairs the path scored
        setattr(row, f"exp_{kind}", agreement(units, same_pairs(
            baseline_times(ids, res.contacts, units, kind, res.chain.residue_names,
                           res.chain.heavy_atom_counts(res.contacts)), times))[0])
    row.exp_units = ", ".join(f"{u.name}={u.stage}:{'-' if not math.isfinite(times[u.name][0]) else round(times[u.name][0], 1)}"
                              for u in units)


def _unscored(chain, res, units, name) -> list[str]:
    """A note for each unit that cannot be timed on this chain: none of the file's rows name
    it, a unit's residues are not in the folded chain, or they hold no native contact."""
    from .protein.experiments import unit_contacts, unit_residues

    where = f"{name} chain {chain.chain_id or '-'}"
    if not units:
        return [f"{where}: no row of the experiments file names this chain: not scored"]
    out = []
    for u in units:
        missing = [k for k, present in enumerate(unit_residues(chain.residue_ids, u)) if not present]
        if missing:
            ranges = ";".join(_range_text(r) for r in (u.ranges[k] for k in missing))
            out.append(f"{where}: unit {u.name} ({ranges}): its residues are not in the folded "
                       f"chain (residues {chain.residue_ids[0]} to {chain.residue_ids[-1]} in "
                       f"file order): not scored")
        elif not len(unit_contacts(chain.residue_ids, res.contacts, u)):
            out.append(f"{where}: unit {u.name} holds no native contact: not scored")
    return out


def _range_text(rng) -> str:
    (a, ai), (b, bi) = rng
    return f"{a}{ai.strip()}-{b}{bi.strip()}"


def _score_starts(row, res, df, units) -> None:
    from .protein.experiments import bootstrap_interval, scores_over_starts
    from .protein.stats import start_first_steps

    per_start = start_first_steps(df, len(res.contacts))
    scores, times = scores_over_starts(res.chain.residue_ids, res.contacts, per_start, units)
    ok = scores[np.isfinite(scores)]
    row.exp_start_scores = scores
    row.exp_starts = int(len(ok))
    if "route" in df.columns:  # per_start and scores follow the converged rows in order
        route = df.set_index("start")["route"]
        row.exp_starts_forward = int(sum(route[s] != "reversed-unfolding"
                                         for (s, _, _), v in zip(per_start, scores) if np.isfinite(v)))
    row.exp_score_starts = float(ok.mean()) if len(ok) else math.nan
    row.exp_ci = bootstrap_interval(ok)
    row.exp_units_starts = ", ".join(
        f"{u.name}={u.stage}:{'-' if not math.isfinite(times[u.name]) else round(times[u.name], 1)}"
        for u in units)


def overall_over_starts(rows) -> tuple[float, float, float]:
    """Pooled agreement over starts across proteins, with its bootstrap interval."""
    from .protein.experiments import pooled_interval

    return pooled_interval([(r.exp_start_scores, r.exp_pairs) for r in rows
                            if r.exp_start_scores is not None and r.exp_pairs])


def _names_structure(row_pdb: str, target, pdb_id: str) -> bool:
    """Whether an experiments row's ``pdb`` names the structure folded for ``target``: the same
    ID or text (case aside), or the same file however the two paths are spelled."""
    if row_pdb.upper() in (pdb_id.upper(), str(target).upper()):
        return True
    a, b = Path(row_pdb), Path(str(target))
    try:
        return a.is_file() and b.is_file() and a.samefile(b)
    except OSError:
        return False


def experiment_targets(units) -> list:
    """(pdb, chain) of every protein in an experiments file, in file order."""
    seen = []
    for u in units:
        if (u.pdb, u.chain or None) not in seen:
            seen.append((u.pdb, u.chain or None))
    return seen


def overall_agreement(rows, field: str = "exp_score") -> tuple[float, int]:
    """Agreement pooled over every protein's (early, late) pairs: of the path (``exp_score``)
    or of a baseline on the same pairs (``exp_<kind>`` for each kind of
    ``protein.experiments.BASELINES``)."""
    scored = [r for r in rows if math.isfinite(getattr(r, field))]
    n = sum(r.exp_pairs for r in scored)
    if not n:
        return math.nan, 0
    return sum(getattr(r, field) * r.exp_pairs for r in scored) / n, n


def baselines_line(rows) -> str:
    """The cheap predictors' overall scores on the path's pairs, and chance."""
    from .protein.experiments import BASELINE_LABELS

    parts = [f"{label} {overall_agreement(rows, f'exp_{kind}')[0]:.2f}"
             for kind, label in BASELINE_LABELS.items()]
    return ", ".join(parts + ["chance 0.50"])


def _pretty_seq(items) -> str:
    from .protein.contacts import pretty

    return ", ".join(pretty(x) for x in items) if items else ""


def _pretty_order(text: str) -> str:
    from .protein.contacts import pretty

    return ", ".join(" = ".join(pretty(x) for x in g) for g in parse_order(text))


def _tau(v: float, n: int) -> str:
    return "" if not math.isfinite(v) else f"{v:+.2f} ({n})"


def markdown_table(rows) -> str:
    """The printed table. The thesis's columns (its APF, PRM and experimental orders, τ) appear
    only when at least one protein is in Table 4.5, the baselines' only when a protein was scored
    against experiment (compare.csv always has them all)."""
    thesis = any(r.thesis_apf or r.thesis_prm or r.experiment for r in rows)
    scored = any(r.exp_pairs for r in rows)
    head = ["PDB", "p (#DOF)", "foldpath (extended start)", "majority over starts"]
    if thesis:
        head += ["thesis APF", "τ vs APF (n)", "thesis PRM", "τ vs PRM (n)", "thesis exp."]
    head.append("Exp. (n pairs)")
    if scored:
        from .protein.experiments import BASELINE_LABELS

        head += list(BASELINE_LABELS.values())
    over = any(r.exp_start_scores is not None for r in rows)
    if over:
        head.append("Exp. over starts [95 % CI]")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        maj = f"{_pretty_seq(r.majority)} ({r.majority_pct:g} %)" if r.majority else ""
        seq = _pretty_seq(r.sequence) if r.status != "unavailable" else f"unavailable: {r.note}"
        if r.route == "reversed-unfolding":
            seq += " *"
        cells = [r.pdb, f"{r.p} ({r.dof})" if r.p else "", seq, maj]
        if thesis:
            cells += [_pretty_order(r.thesis_apf), _tau(r.tau_apf, r.common_apf),
                      _pretty_order(r.thesis_prm), _tau(r.tau_prm, r.common_prm), r.experiment]
        cells.append(_tau_plain(r.exp_score, r.exp_pairs))
        if scored:
            cells += [_plain(getattr(r, f"exp_{kind}")) for kind in BASELINE_LABELS]
        lines.append("| " + " | ".join(cells + ([_over_starts(r)] if over else [])) + " |")
    if any(r.route == "reversed-unfolding" for r in rows):
        lines.append("\n\\* the fallback's pathway (the unfolding from the native read backwards, "
                     "its angle weights the reciprocal of the attraction's), not the forward flow "
                     "of the chosen attraction, which did not converge: its order is the "
                     "unfolding's")
    score, n = overall_agreement(rows)
    if n:
        lines.append(f"\nAgreement with experiment over all proteins: {score:.2f} ({n} pairs); "
                     f"on the same pairs {baselines_line(rows)}")
    if over:
        point, lo, hi = overall_over_starts(rows)
        if math.isfinite(point):
            lines.append(f"Over perturbed starts: {point:.2f} [95 % CI {lo:.2f}, {hi:.2f}]; "
                         f"{baselines_line(rows)}{_left_out(rows)}")
    return "\n".join(lines)


def _left_out(rows) -> str:
    """The proteins with scored pairs but no scored start, which the pooled score leaves out."""
    gone = [r.pdb for r in rows if r.exp_pairs and r.exp_start_scores is not None
            and r.exp_starts == 0]
    return f" (left out, no start scored: {', '.join(gone)})" if gone else ""


def _over_starts(r) -> str:
    if not math.isfinite(r.exp_score_starts):
        return ""
    lo, hi = r.exp_ci
    fallback = r.exp_starts - r.exp_starts_forward
    note = f", {fallback} by the fallback" if fallback > 0 else ""
    return f"{r.exp_score_starts:.2f} [{lo:.2f}, {hi:.2f}] ({r.exp_starts} starts{note})"


def _plain(v: float) -> str:
    return "" if not math.isfinite(v) else f"{v:.2f}"


def _tau_plain(v: float, n: int) -> str:
    return "" if not math.isfinite(v) else f"{v:.2f} ({n})"


def _f4(v: float) -> str:
    return "" if not math.isfinite(v) else f"{v:.4f}"


def write_compare(rows, out: Path) -> None:
    from .protein.experiments import BASELINES

    out.mkdir(parents=True, exist_ok=True)
    with open(out / "compare.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["pdb", "p", "dof", "status", "route", "final_rmsd", "sequence", "majority",
                    "majority_pct",
                    "thesis_apf", "tau_apf", "common_apf", "thesis_prm", "tau_prm", "common_prm",
                    "experiment", "exp_score", "exp_pairs",
                    *(f"exp_{kind}" for kind in BASELINES), "exp_units", "exp_starts",
                    "exp_starts_forward",
                    "exp_score_starts",
                    "exp_ci_low", "exp_ci_high",
                    "exp_units_starts", "note"])
        for r in rows:
            w.writerow([r.pdb, r.p, r.dof, r.status, r.route,
                        f"{r.rmsd:.3f}" if math.isfinite(r.rmsd) else "",
                        " ".join(r.sequence), " ".join(r.majority or []),
                        "" if r.majority_pct is None else r.majority_pct, r.thesis_apf,
                        "" if not math.isfinite(r.tau_apf) else f"{r.tau_apf:.4f}", r.common_apf,
                        r.thesis_prm, "" if not math.isfinite(r.tau_prm) else f"{r.tau_prm:.4f}",
                        r.common_prm, r.experiment,
                        _f4(r.exp_score), r.exp_pairs,
                        *(_f4(getattr(r, f"exp_{kind}")) for kind in BASELINES), r.exp_units,
                        r.exp_starts,
                        r.exp_starts_forward,
                        _f4(r.exp_score_starts), _f4(r.exp_ci[0]), _f4(r.exp_ci[1]),
                        r.exp_units_starts, r.note])
    text = ("# Comparative study (Table 4.5)\n\n" + markdown_table(rows) + "\n\n"
            "τ: Kendall's τ-b between foldpath's order and the thesis's, over the items both contain "
            "(their number in brackets); items in only one sequence are left out, the PRM column's ties "
            "are tied ranks.\n")
    (out / "compare.md").write_text(text)
