"""Formation order against experiment: structural units that experiments call early or late.

An experiments file (CSV, ``#`` comment lines allowed) has one row per unit:
``pdb, chain, unit, residues, stage, evidence, source``. ``residues`` uses the structure file's
own residue numbers: one range (``42-55``: the native contacts inside it) or two ranges
(``1-8;50-56``: the native contacts between them). ``stage`` is ``early`` or ``late``.

On a path, a unit's time is the mean first-formation step of its native contacts. The agreement
score of a protein is the fraction of its (early, late) unit pairs that the path orders
correctly (the early unit's time lower; a tie counts one half), with n, the number of pairs
whose two units both have contacts.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError, SelectionError
from .shipped import shipped
from .structure import _rkey, parse_residue_range, residue_run

__all__ = ["Unit", "read_experiments", "unit_contacts", "unit_times", "agreement", "COLUMNS",
           "scores_over_starts", "bootstrap_interval", "pooled_interval", "BASELINES",
           "BASELINE_LABELS", "baseline_times", "contact_count_correlation",
           "segment_phi_correlation"]

COLUMNS = ("pdb", "chain", "unit", "residues", "stage", "evidence", "source")


@dataclass(frozen=True)
class Unit:
    """A structural unit: ``ranges`` is one or two ((num, icode), (num, icode)) ranges."""

    pdb: str
    chain: str
    name: str
    ranges: tuple
    stage: str
    evidence: str = ""
    source: str = ""


def _ranges(text: str) -> tuple:
    parts = [t for t in text.split(";") if t.strip()]
    if not 1 <= len(parts) <= 2:
        raise ValueError("give one range (a-b) or two (a-b;c-d)")
    out = []
    for t in parts:
        try:
            out.append(parse_residue_range(t))
        except SelectionError as e:
            raise ValueError(str(e).split(" (")[0].replace("residue range", "range"))
    return tuple(out)


def _beside(pdb: str, folder: Path) -> str:
    """A row's structure: a relative file path that does not exist from here but does from the
    experiments file's folder is that file (a table kept beside its structures works from any
    folder); anything else (an ID, a path found from here) as written."""
    p = Path(pdb)
    if p.is_absolute() or p.exists() or not (folder / p).is_file():
        return pdb
    return str(folder / p)


def read_experiments(path: str | Path) -> list[Unit]:
    """Every unit of an experiments file; a bad row is an error naming the file and the line.
    ``data/experiments.csv`` (or another ``data/…`` name) that is not in the current folder is
    the shipped file (``shipped.shipped``)."""
    path = shipped(path)
    if path.is_dir():
        raise ParameterError("is a directory, not an experiments file", str(path))
    if not path.is_file():
        raise ParameterError("no such experiments file", str(path))
    try:
        text = path.read_text(encoding="utf-8-sig")  # -sig: a spreadsheet's byte-order mark
    except UnicodeDecodeError:
        raise ParameterError("not a text file (an experiments file is CSV text)", str(path))
    lines = [(n, l) for n, l in enumerate(text.splitlines(), start=1)
             if l.strip() and not l.lstrip().startswith("#")]
    if not lines:
        raise ParameterError("the experiments file is empty", str(path))
    rows = list(csv.reader([l for _, l in lines]))
    head = [h.strip().lower() for h in rows[0]]
    missing = [c for c in COLUMNS[:5] if c not in head]
    if missing:
        raise ParameterError(f"missing column(s) {', '.join(missing)} (need {', '.join(COLUMNS)})",
                             str(path))
    units, seen = [], {}
    for (line, _), row in zip(lines[1:], rows[1:]):
        rec = dict(zip(head, (c.strip() for c in row)))
        where = f"{path}, line {line}"
        if len(row) < len(head):
            raise ParameterError(f"expected {len(head)} fields, got {len(row)}", where)
        stage = rec["stage"].lower()
        if stage not in ("early", "late"):
            raise ParameterError(f"stage must be early or late, not {rec['stage']!r}", where)
        if not rec["pdb"] or not rec["unit"]:
            raise ParameterError("pdb and unit must not be empty", where)
        try:
            ranges = _ranges(rec["residues"])
        except ValueError as e:
            raise ParameterError(f"residues {rec['residues']!r}: {e}", where)
        key = (rec["pdb"].upper(), rec["unit"])  # a unit is timed by name: a second row of it
        for chain, other in seen.get(key, ()):  # would replace the first; no chain: any chain
            if chain == rec["chain"] or not chain or not rec["chain"]:
                raise ParameterError(f"unit {rec['unit']} of {rec['pdb']} is named on line "
                                     f"{other} too (one row per unit)", where)
        seen.setdefault(key, []).append((rec["chain"], line))
        units.append(Unit(_beside(rec["pdb"], path.parent), rec["chain"], rec["unit"], ranges, stage,
                          rec.get("evidence", ""), rec.get("source", "")))
    if not units:
        raise ParameterError("the experiments file has a header but no units", str(path))
    return units


def _inside(keys, rng) -> np.ndarray:
    """The residues of range ``rng`` as the loader reads a range (``structure.residue_run``): the
    run in file order from its first residue to its last, where numbers need not rise."""
    out = np.zeros(len(keys), dtype=bool)
    run = residue_run(list(keys), *rng)
    if run is not None:
        out[run[0]:run[1] + 1] = True
    return out


def unit_residues(residue_ids, unit: Unit) -> list[bool]:
    """For each of a unit's ranges, whether the chain holds any residue of it."""
    keys = [_rkey(r) for r in residue_ids]
    return [bool(_inside(keys, rng).any()) for rng in unit.ranges]


def unit_contacts(residue_ids, contacts: np.ndarray, unit: Unit) -> np.ndarray:
    """Indices (into ``contacts``) of the native contacts a unit covers."""
    keys = [_rkey(r) for r in residue_ids]
    i, j = contacts[:, 0], contacts[:, 1]
    a = _inside(keys, unit.ranges[0])
    if len(unit.ranges) == 1:
        sel = a[i] & a[j]
    else:
        b = _inside(keys, unit.ranges[1])
        sel = (a[i] & b[j]) | (b[i] & a[j])
    return np.flatnonzero(sel)


def unit_times(residue_ids, contacts: np.ndarray, first_step: np.ndarray, units,
               reduce=np.mean) -> dict:
    """{unit name: (mean first-formation step or NaN, number of contacts)} for ``units``;
    ``reduce`` (of the formed contacts' steps) in place of the mean for another reading."""
    return _times({u.name: unit_contacts(residue_ids, contacts, u) for u in units}, first_step,
                  reduce)


def _times(idx: dict, first_step: np.ndarray, reduce=np.mean) -> dict:
    out = {}
    for name, i in idx.items():
        formed = first_step[i][first_step[i] >= 0]
        out[name] = (float(reduce(formed)) if len(formed) else math.nan, int(len(i)))
    return out


# predictors from the native alone, scored as a path is
BASELINES = ("local", "size", "burial", "energy", "segments")
BASELINE_LABELS = {"local": "local-first", "size": "size-first", "burial": "burial-first",
                   "energy": "energy-first", "segments": "two-segment"}


def baseline_times(residue_ids, contacts: np.ndarray, units, kind: str,
                   residue_names=None, atom_counts=None) -> dict:
    """A predictor's unit "times" from the native alone, in :func:`unit_times`' form.

    ``local`` (local-first): the mean sequence separation |i − j| of the unit's native contacts,
    so units of short-range contacts come first. ``size`` (size-first): minus the unit's number
    of native contacts, so the units with the most contacts come first. ``burial``
    (burial-first): minus the mean, over the residues of the unit's native contacts, of each
    residue's number of native contacts with the whole chain, so the units made of the most
    buried residues come first (the unit-level form of the contact-count baseline of a Φ
    comparison). ``energy`` (energy-first): minus the mean contact energy −e_ij (Miyazawa &
    Jernigan 1996, by the residues' ``residue_names``) of the unit's native contacts, so the
    units of the most strongly interacting (hydrophobic) contacts come first, however many
    contacts they have. ``segments`` (two-segment): the number of native residues at which the
    unit forms in a statistical model of at most two native segments joined by a disordered loop
    (:mod:`.segments`: the contacts' energies in kT, ``energetics.model_energies`` of their MJ
    energies and ``atom_counts``, their native heavy-atom contacts; the folding midpoint, a
    loop's closure entropy), so a unit of long-range contacts can form before the chain between
    them; chains longer than ``segments.MAX_RESIDUES`` have no times (NaN). A unit without native
    contacts has no time (NaN).
    """
    if kind not in BASELINES:
        raise ValueError(f"unknown baseline {kind!r} ({', '.join(BASELINES)})")
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    if kind in ("energy", "segments"):
        if residue_names is None:
            raise ValueError(f"the {BASELINE_LABELS[kind]} baseline needs the residue names")
        from .energetics import contact_energies, model_energies
    if kind == "segments":
        return _segment_times(residue_ids, contacts, units,
                              model_energies(residue_names, contacts, atom_counts))
    if kind == "energy":
        energy = contact_energies(residue_names, contacts)
    per_residue = np.bincount(contacts.ravel(), minlength=len(residue_ids))
    out = {}
    for u in units:
        idx = unit_contacts(residue_ids, contacts, u)
        if not len(idx):
            out[u.name] = (math.nan, 0)
        elif kind == "local":
            sep = np.abs(contacts[idx, 1] - contacts[idx, 0])
            out[u.name] = (float(sep.mean()), int(len(idx)))
        elif kind == "size":
            out[u.name] = (-float(len(idx)), int(len(idx)))
        elif kind == "energy":
            out[u.name] = (-float(energy[idx].mean()), int(len(idx)))
        else:
            residues = np.unique(contacts[idx].ravel())
            out[u.name] = (-float(per_residue[residues].mean()), int(len(idx)))
    return out


def _segment_times(residue_ids, contacts, units, energy) -> dict:
    from .segments import MAX_RESIDUES, segment_unit_times

    idx = [unit_contacts(residue_ids, contacts, u) for u in units]
    n = len(residue_ids)
    if n > MAX_RESIDUES or not len(contacts):
        return {u.name: (math.nan, int(len(i))) for u, i in zip(units, idx)}
    t = segment_unit_times(n, np.sort(contacts, axis=1), energy, idx)
    return {u.name: (v, int(len(i))) for u, v, i in zip(units, t, idx)}


def same_pairs(times: dict, reference: dict) -> dict:
    """``times`` with the units that have no time in ``reference`` left out (NaN), so a
    predictor is scored on the pairs a path scored."""
    return {k: ((v, n) if math.isfinite(reference[k][0]) else (math.nan, n))
            for k, (v, n) in times.items()}


def contact_count_correlation(profile, phi) -> dict:
    """The contact-count baseline of a Φ comparison: Spearman and Pearson correlations of each
    residue's number of native contacts with its Φ-value, over the residues ``profile`` (with
    columns residue, n_contacts, fraction) and ``phi`` (residue, phi) share with a formation
    fraction."""
    from scipy import stats

    m = profile.merge(phi, on="residue").dropna(subset=["fraction", "phi"])
    return {"n": int(len(m)),
            "spearman": float(stats.spearmanr(m["n_contacts"], m["phi"])[0]),
            "pearson": float(stats.pearsonr(m["n_contacts"], m["phi"])[0])}


def segment_phi_correlation(profile, contacts, phi) -> dict:
    """The two-segment model's Φ baseline: each residue's probability of being native at the top
    of the model's free-energy profile (:mod:`.segments`, the contacts' MJ energies) against
    its Φ-value, Spearman and Pearson over the residues ``profile`` (residue, name, fraction, in
    chain order) and ``phi`` share with a formation fraction; None for both when the chain is
    longer than ``segments.MAX_RESIDUES`` or has no contact. ``contacts``: (c, 2) indices into
    the profile's rows."""
    from scipy import stats

    from .energetics import contact_energies
    from .segments import MAX_RESIDUES, segment_model

    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    n = len(profile)
    if n > MAX_RESIDUES or not len(contacts):
        return {"spearman": None, "pearson": None}
    c = np.sort(contacts, axis=1)
    model = segment_model(n, c, contact_energies(list(profile["name"]), c), at_top=True)
    m = profile.assign(native=model.residues).merge(phi, on="residue").dropna(
        subset=["fraction", "phi"])
    return {"spearman": float(stats.spearmanr(m["native"], m["phi"])[0]),
            "pearson": float(stats.pearsonr(m["native"], m["phi"])[0])}


def agreement(units, times: dict) -> tuple[float, int]:
    """(fraction of (early, late) pairs ordered correctly, n pairs); NaN with no pair."""
    early = [u.name for u in units if u.stage == "early" and math.isfinite(times[u.name][0])]
    late = [u.name for u in units if u.stage == "late" and math.isfinite(times[u.name][0])]
    score, n = 0.0, 0
    for e in early:
        for lt in late:
            te, tl = times[e][0], times[lt][0]
            score += 1.0 if te < tl else 0.5 if te == tl else 0.0
            n += 1
    return (score / n if n else math.nan), n


def scores_over_starts(residue_ids, contacts: np.ndarray, per_start, units) -> tuple[np.ndarray, dict]:
    """Agreement score of every start (``per_start``: (start, q50_step, first_steps) as from
    ``stats.start_first_steps``), NaN for a start without a scored pair, and each unit's
    mean time over the starts that form it."""
    scores, times = [], {u.name: [] for u in units}
    idx = {u.name: unit_contacts(residue_ids, contacts, u) for u in units}  # once, not per start
    for _, _, first in per_start:
        t = _times(idx, first)
        scores.append(agreement(units, t)[0])
        for name, (v, _) in t.items():
            if math.isfinite(v):
                times[name].append(v)
    mean_times = {k: (float(np.mean(v)) if v else math.nan) for k, v in times.items()}
    return np.array(scores, dtype=float), mean_times


def _rng(seed):
    return np.random.default_rng(seed)


def bootstrap_interval(values, level: float = 0.95, n_boot: int = 2000, seed: int = 0
                       ) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``values`` (NaNs dropped); NaNs with none."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return math.nan, math.nan
    means = v[_rng(seed).integers(0, len(v), size=(n_boot, len(v)))].mean(axis=1)
    a = (1 - level) / 2
    return float(np.quantile(means, a)), float(np.quantile(means, 1 - a))


def pooled_interval(groups, level: float = 0.95, n_boot: int = 2000, seed: int = 0
                    ) -> tuple[float, float, float]:
    """(pooled score, low, high) over proteins: ``groups`` is a list of (per-start scores,
    n pairs); the pooled score weights each protein's mean by its n pairs, and the interval
    resamples each protein's starts independently."""
    groups = [(np.asarray(s, dtype=float)[np.isfinite(s)], n) for s, n in groups]
    groups = [(s, n) for s, n in groups if len(s) and n > 0]
    if not groups:
        return math.nan, math.nan, math.nan
    w = np.array([n for _, n in groups], dtype=float)
    point = float(np.dot(w, [s.mean() for s, _ in groups]) / w.sum())
    rng = _rng(seed)
    boot = np.zeros(n_boot)
    for (s, _), wi in zip(groups, w):
        boot += wi * s[rng.integers(0, len(s), size=(n_boot, len(s)))].mean(axis=1)
    boot /= w.sum()
    a = (1 - level) / 2
    return point, float(np.quantile(boot, a)), float(np.quantile(boot, 1 - a))
