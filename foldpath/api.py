"""The Python API: load a structure, fold it, run batches and comparisons, read results back.

Everything the command line does goes through these calls, so a script and ``foldpath fold`` take
the same path with the same defaults. Tables come back as pandas DataFrames, trajectories as
arrays (frames × p × 3, Å), figures as ``matplotlib.figure.Figure`` objects (no backend is set).

>>> import foldpath
>>> path = foldpath.fold("1BDD")                     # a shipped ID, a file, or a Chain
>>> path.status, path.sequence                       # doctest: +SKIP
('converged', ['a1', 'a3', 'a2', 'a2-a3', 'a1-a3'])
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import warnings
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

__all__ = ["load", "fold", "batch", "compare", "read", "Pathway", "BatchResult", "FoldParams"]

from .protein.fold import FoldParams  # noqa: E402  (re-exported: every parameter of a fold)



def load(path_or_id, chain: str | None = None, residues: str | None = None,
         regions: str | None = None, preset: str | None = None, model: int | None = None,
         gaps: str = "bridge"):
    """A :class:`~foldpath.protein.Chain` from a PDB/mmCIF file or an ID.

    Parameters
    ----------
    path_or_id : a file (.pdb, .cif, .gz too) or an ID: a shipped structure (``"1BDD"``), the
        cache (``FOLDPATH_CACHE``) or RCSB.
    chain : chain ID; several as ``"A,B"`` are joined by virtual links into one chain.
    residues : ``"START-END"`` in PDB numbering.
    regions : secondary-structure elements, e.g. ``"a1=9-18,b1=24-30"`` (PDB numbers).
    preset : ``"thesis"``: the thesis's own regions for 1BDD and 1GB1.
    gaps : chain breaks: ``"bridge"`` (virtual link), ``"refuse"`` or ``"longest"``.
    """
    from .errors import ParameterError
    from .protein import apply_regions, load_chain, resolve

    if not isinstance(path_or_id, (str, os.PathLike)) or not str(path_or_id).strip():
        raise ParameterError(f"load needs a file or an ID, not {path_or_id!r}")
    for name, v in (("chain", chain), ("residues", residues), ("regions", regions),
                    ("preset", preset)):
        if v is not None and not isinstance(v, str):
            raise ParameterError(f"{name} must be text (e.g. {_EXAMPLES[name]}), not {v!r}")
    if model is not None and (isinstance(model, bool) or not isinstance(model, (int, np.integer))):
        raise ParameterError(f"model must be a whole number (1-based), not {model!r}")
    ch = load_chain(resolve(path_or_id), chain=chain, model=model, residues=residues, gaps=gaps)
    return apply_regions(ch, regions=regions, preset=preset)


_EXAMPLES = {"chain": '"A" or "A,B"', "residues": '"5-60"', "regions": '"a1=9-18,b1=24-30"',
             "preset": '"thesis"'}


def _chain(chain_or_path):
    from .protein import Chain

    return chain_or_path if isinstance(chain_or_path, Chain) else load(chain_or_path)


def _params(params: FoldParams | None, overrides: dict) -> FoldParams:
    from .errors import ParameterError

    base = params or FoldParams()
    known = {f.name for f in fields(FoldParams)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ParameterError(f"unknown fold parameter(s): {', '.join(unknown)}")
    return replace(base, **overrides)


def fold(chain_or_path, start=None, params: FoldParams | None = None, **overrides) -> "Pathway":
    """Fold a chain from the extended start (or ``start``) to its native structure.

    Parameters
    ----------
    chain_or_path : a Chain, a file, or an ID (see :func:`load`).
    start : torsions (2p − 5,) in radians, or a Chain of the same residues.
    params : :class:`FoldParams`; keyword overrides (``escape="flip"``, ``bead_cap=0.5``,
        ``bead_cap=0`` for the thesis's rule, …) replace single fields.
    """
    import warnings

    from .protein.fold import fold as fold_chain

    ch = _chain(chain_or_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = fold_chain(ch, _params(params, overrides), start=start)
    return Pathway.from_result(res)


def read_phi(phi_file):
    """A Φ file (CSV: ``residue`` in the structure's numbering, ``phi``) as a DataFrame, its
    ``phi`` column numbers; a ParameterError naming the file when it cannot be read, lacks a
    column or holds a cell that is not a number (``foldpath fold --phi`` reads it before the
    fold). ``data/phi/ID.csv`` that is not in the current folder is the shipped file."""
    import pandas as pd

    from .errors import ParameterError
    from .protein.shipped import shipped

    try:
        phi = pd.read_csv(shipped(phi_file), comment="#", dtype={"residue": str})
    except (OSError, ValueError) as e:  # ValueError: pandas' parse errors, a binary file
        raise ParameterError(f"cannot read Φ-values: {' '.join(str(e).split())}", str(phi_file))
    if not {"residue", "phi"} <= set(phi.columns):
        raise ParameterError("a Φ file needs the columns residue and phi", str(phi_file))
    phi["residue"] = phi["residue"].str.strip()  # "10 " is residue 10, in the check and the join
    return _numeric_phi(phi, str(phi_file))


def _numeric_phi(phi, where: str):
    """The Φ table with its ``phi`` column as numbers (an empty cell: no value); a cell that is
    not a number is an error naming its row."""
    import pandas as pd

    from .errors import ParameterError

    values = pd.to_numeric(phi["phi"], errors="coerce")
    bad = values.isna() & phi["phi"].notna() & (phi["phi"].astype(str).str.strip() != "")
    if bad.any():
        row = int(bad.to_numpy().nonzero()[0][0])
        raise ParameterError(f"residue {phi['residue'].iloc[row]}: Φ {phi['phi'].iloc[row]!r} is "
                             "not a number", where)
    inf = ~np.isfinite(values) & values.notna()
    if inf.any():
        row = int(inf.to_numpy().nonzero()[0][0])
        raise ParameterError(f"residue {phi['residue'].iloc[row]}: Φ {values.iloc[row]:g} is "
                             "not finite", where)
    named = phi["residue"][phi["residue"].notna()].astype(str)
    twice = named[named.duplicated() & (named != "")]
    if len(twice):
        raise ParameterError(f"residue {twice.iloc[0]} has two rows (one Φ-value per residue)",
                             where)
    out = phi.copy()
    out["phi"] = values
    return out


def phi_rows_in(phi, residue_ids) -> list[str]:
    """The residues of a Φ table (``read_phi``) with a Φ-value that the chain holds."""
    ids = set(residue_ids)
    have = phi[phi["phi"].notna() & phi["residue"].notna()]
    return [r for r in have["residue"] if r in ids]


def _finite_or_none(x: float):
    """A correlation as JSON can hold it: None where it is undefined (a constant column)."""
    return float(x) if np.isfinite(x) else None


class Pathway:
    """One folding pathway: its summary, tables, trajectory and figures, held in memory.

    A fold's Pathway builds its tables (DataFrames) and trajectory from the fold itself, on first
    use; one read back from a folder (:func:`read`) holds what was read. Files are written only
    by :meth:`save` and read only by :func:`read`.

    Attributes
    ----------
    summary : dict, what ``summary.json`` holds (status, steps, RMSD, sequence, parameters, …).
    trajectory : ndarray (frames, p, 3), Å, every stored frame superposed on the native.
    frame_steps : ndarray (frames,), the step of each frame.
    native : ndarray (p, 3), Å.
    result : the in-memory :class:`~foldpath.protein.fold.FoldResult` (None when read back).
    """

    def __init__(self, summary: dict, tables: dict, trajectory: np.ndarray | None,
                 frame_steps: np.ndarray, native: np.ndarray, result=None,
                 folder: Path | None = None, record=None):
        self.summary = summary
        self._tables = tables  # file name → DataFrame; made on first use for an in-memory result
        self._trajectory = trajectory
        self.frame_steps = frame_steps
        self.native = native
        self.result = result
        self._folder = folder  # where it was read from (None for a fold in memory)
        self._record = record  # what the figures need, when read back (plot.FoldRecord)

    @classmethod
    def from_result(cls, res) -> "Pathway":
        from .protein.output import summary_dict

        return cls(summary_dict(res), {}, None, np.asarray(res.run.frame_steps),
                   np.asarray(res.chain.coords), result=res)

    @property
    def trajectory(self) -> np.ndarray:
        """Every stored frame (frames, p, 3), Å, superposed on the native (made on first use)."""
        if self._trajectory is None:
            self._trajectory = self.result.trajectory()
        return self._trajectory

    def fold_record(self):
        """What the figures and the player need (:class:`~foldpath.plot.FoldRecord`)."""
        from .plot import FoldRecord

        if self._record is None:
            self._record = FoldRecord.from_result(self.result)
        return self._record

    # -- summary
    @property
    def status(self) -> str:
        return self.summary["status"]

    @property
    def sequence(self) -> list:
        """Formation sequence, ASCII names (``a1``, ``b1-b2``)."""
        return list(self.summary["sequence"])

    @property
    def steps(self) -> int:
        return int(self.summary["steps"])

    @property
    def final_rmsd(self) -> float:
        return float(self.summary["final_rmsd"])

    @property
    def notes(self) -> list:
        return list(self.summary["notes"])

    # -- tables
    def _frame(self, name: str):
        """A copy of table ``name`` (a fold folder's file name), built on first use."""
        if name not in self._tables:
            from .protein.output import table_frame

            self._tables[name] = table_frame(self.result, name)
        return self._tables[name].copy()

    @property
    def table(self):
        """Formation table (Table 4.1 layout): mean first-formation step, NaN for N/A."""
        return self.formation_table()

    def formation_table(self):
        return self._frame("formation_table.csv")

    def contacts(self):
        """Native contacts: i, j (1-based), residue IDs, elements, native distance (Å), first step."""
        return self._frame("contacts.csv")

    def series(self):
        """Per step: γ (deg²), log β, log φ̂, φ̌, k, Q, halvings, largest bead move and swept
        clearance (Å), the escape kept at that step."""
        return self._frame("series.csv")

    def profile(self):
        """Per residue: the fraction of its native contacts formed when Q first reaches 0.5
        (index, residue, name, n_contacts, fraction; NaN without native contacts)."""
        return self._frame("profile.csv")

    def phi_correlation(self, phi_file) -> dict:
        """Spearman and Pearson correlations of :meth:`profile` with experimental Φ-values, and
        beside them the contact-count baseline's (each residue's number of native contacts
        against its Φ, over the same residues: ``contact_count_spearman``, ``..._pearson``) and
        the two-segment model's (each residue's probability of being native at the model's
        transition state: ``segments_spearman``, ``..._pearson``; None past 250 residues).

        ``phi_file``: CSV with columns ``residue`` (the structure's numbering) and ``phi``.
        A correlation that is undefined (a constant profile: the path never reached Q = 0.5) is
        None.
        """
        from scipy import stats

        from .errors import ParameterError

        phi = read_phi(phi_file)
        m = self.profile().merge(phi, on="residue").dropna(subset=["fraction", "phi"])
        if len(m) < 3:
            known = set(self.profile()["residue"])
            away = [r for r in phi["residue"] if r not in known]
            raise ParameterError(f"only {len(m)} residue(s) with both a Φ-value and native "
                                 "contacts; need 3" + (f" ({len(away)} of the file's residues are "
                                 f"not in the chain, e.g. {away[0]})" if away else ""),
                                 str(phi_file))
        if m["phi"].nunique() < 2:
            raise ParameterError("every Φ-value of the residues compared is the same: no "
                                 "correlation to compute", str(phi_file))
        from .protein.experiments import contact_count_correlation, segment_phi_correlation

        with warnings.catch_warnings():  # a constant profile (Q never reached 0.5): no value
            warnings.simplefilter("ignore")
            base = contact_count_correlation(self.profile(), phi)
            seg = segment_phi_correlation(self.profile(), self._contact_indices(), phi)
            spearman = stats.spearmanr(m["fraction"], m["phi"])[0]
            pearson = stats.pearsonr(m["fraction"], m["phi"])[0]
        return {"n": int(len(m)), "spearman": _finite_or_none(spearman),
                "pearson": _finite_or_none(pearson),
                "contact_count_spearman": _finite_or_none(base["spearman"]),
                "contact_count_pearson": _finite_or_none(base["pearson"]),
                "segments_spearman": _finite_or_none(seg["spearman"]),
                "segments_pearson": _finite_or_none(seg["pearson"])}

    def _contact_indices(self) -> np.ndarray:
        """The native contacts (c, 2) as row indices of :meth:`profile` (contacts.csv's i, j
        count the beads from 1, in the profile's order)."""
        c = self._frame("contacts.csv")
        return np.stack([c["i"].to_numpy(), c["j"].to_numpy()], axis=1).astype(np.int64) - 1

    # -- files and figures
    def save(self, folder) -> Path:
        """Write the result folder (summary.json, the CSV tables, trajectory.pdb, native.pdb)."""
        from .protein.io import write_fold

        if self.result is not None:
            return write_fold(self.result, folder)
        folder = Path(folder)
        if folder.resolve() != Path(self._folder).resolve():
            shutil.copytree(self._folder, folder, dirs_exist_ok=True)
        return folder

    def plot(self, kind: str = "contact_formation"):
        """One of the fold figures as a matplotlib Figure: contact_map, snapshots, time_series,
        contact_formation, profile."""
        from . import plot as P
        from .errors import ParameterError

        if kind not in P.FOLD_FIGURES:
            raise ParameterError(f"unknown figure {kind!r} ({', '.join(P.FOLD_FIGURES)})")
        return getattr(P, kind)(self.fold_record())

    def view(self, height: int = 640):
        """The pathway player (the one in report.html): shown inline in a notebook; ``.save(path)``
        writes it as a page, ``.html`` is its text. docs/viewer.md."""
        from .viewer import PlayerView, player_data, record_of

        return PlayerView(player_data(record_of(self)), height=height)

    def __repr__(self) -> str:
        return (f"<Pathway {self.summary['pdb']} chain {self.summary['chain']}: {self.status}, "
                f"{self.steps} steps, RMSD {self.final_rmsd:.2f} Å, {', '.join(self.sequence)}>")


def read(folder):
    """Read a result folder back: a fold folder → :class:`Pathway`, a batch folder →
    :class:`BatchResult`."""
    from .errors import ParameterError
    from .plot import FoldRecord
    from .protein.io import read_fold_arrays, read_fold_frames, read_summary, reading

    folder = Path(folder)
    try:
        with reading(folder):  # a damaged file: one ParameterError naming the folder
            if (folder / "starts.csv").exists():
                return BatchResult.from_dir(folder)
            summary = read_summary(folder)
            record = FoldRecord(**read_fold_arrays(folder))  # trajectory, native, figure arrays
            return Pathway(summary, read_fold_frames(folder), record.frames, record.frame_steps,
                           record.native, folder=folder, record=record)
    except FileNotFoundError as e:
        raise ParameterError(f"{Path(e.filename).name} is missing: not a whole fold folder",
                             str(folder)) from e


class BatchResult:
    """A batch over perturbed starts: ``starts`` (one row per start), ``sequences`` (each distinct
    formation sequence with its count and percentage over converged starts), ``summary``."""

    def __init__(self, starts, summary: dict, folder: Path | None, profile=None):
        self.starts = starts
        self.summary = summary
        self.folder = folder
        self._profile = profile

    @classmethod
    def from_dir(cls, folder) -> "BatchResult":
        import pandas as pd

        from .protein.io import read_starts

        folder = Path(folder)
        summary = json.loads((folder / "summary.json").read_text()) if (folder / "summary.json").exists() else {}
        prof = (pd.read_csv(folder / "profile.csv", comment="#", dtype={"residue": str})
                if (folder / "profile.csv").exists() else None)
        return cls(read_starts(folder), summary, folder, prof)

    def profile(self):
        """Per residue (DataFrame): the formation profile at Q = 0.5 averaged over the converged
        starts (``fraction``), its ``std`` and ``n_starts``; None for an unfinished batch."""
        return self._profile

    def path(self, start: int, chain=None) -> "Pathway":
        """Start ``start``'s pathway, with its frames: folded again from the same perturbed start
        with the same seed (a batch keeps no frames). ``chain``: the batch's chain, a file or an
        ID (default: its PDB ID, as :func:`load` finds it); its coordinates must be the batch's."""
        from .protein.batch import refold_start
        from .protein.io import read_batch_identity

        ident = read_batch_identity(self.folder)
        if chain is None:
            chain = load(ident["pdb"], chain=ident["chain"],
                         residues="-".join(ident["residues"]), model=ident.get("model"))
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = refold_start(_chain(chain), ident, int(start))
        return Pathway.from_result(res)

    def view(self, start: int = 0, chain=None, height: int = 640):
        """The pathway player of one start (:meth:`path`, :meth:`Pathway.view`)."""
        return self.path(start, chain).view(height=height)

    @property
    def sequences(self):
        import pandas as pd

        from .protein.stats import sequence_counts

        rows, total = sequence_counts(self.starts)
        return pd.DataFrame([dict(sequence=s, count=n, percent=pct) for s, n, pct in rows],
                            columns=["sequence", "count", "percent"])

    def __repr__(self) -> str:
        return f"<BatchResult {len(self.starts)} starts, {len(self.sequences)} distinct sequences>"


def batch(chain_or_path, starts: int = 100, seed: int = 0, magnitude: float | None = None,
          workers: int | None = None, scheduler: str | None = None, client=None, out=None,
          params: FoldParams | None = None, progress: bool = False, **overrides) -> BatchResult:
    """Fold ``starts`` perturbed starts (docs/method.md §5); resumable when ``out`` is given.

    magnitude : total perturbation M, radians (default 4π). Local processes by default; a Dask
    cluster with ``scheduler`` (an address, e.g. ``"tcp://host:8786"``) or ``client``. The result
    does not depend on which, nor on ``workers``. Without ``out`` the batch runs in a temporary folder that is removed afterwards.
    """
    from .plot import write_batch_figures
    from .protein.batch import DEFAULT_MAGNITUDE, BatchSpec, run_batch

    ch = _chain(chain_or_path)
    spec = BatchSpec(starts=starts, seed=seed,
                     magnitude=DEFAULT_MAGNITUDE if magnitude is None else magnitude,
                     params=_params(params, overrides))
    if out is not None:
        run_batch(ch, spec, Path(out), workers=workers, client=client, scheduler=scheduler,
                  progress=progress, figures=write_batch_figures)
        return BatchResult.from_dir(out)
    tmp = Path(tempfile.mkdtemp(prefix="foldpath-batch-"))
    try:
        run_batch(ch, spec, tmp / "batch", workers=workers, client=client, scheduler=scheduler,
                  progress=progress, figures=write_batch_figures)
        res = BatchResult.from_dir(tmp / "batch")
        res.folder = None
        return res
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def compare(targets=(), starts: int = 0, params: FoldParams | None = None, workers=None, out=None,
            experiments=None, **overrides):
    """Table 4.5 for ``targets`` (files or IDs): each protein's formation sequence, Kendall τ
    against the thesis's APF and PRM orders where the thesis lists it, and with ``experiments``
    (an experiments CSV, e.g. ``data/experiments.csv``) the agreement with experiment
    (``exp_score`` over ``exp_pairs``; every protein of the file when ``targets`` is empty).
    Returns a DataFrame."""
    import pandas as pd

    from .comparison import compare_proteins, experiment_targets

    units = None
    if experiments is not None:
        from .protein.experiments import read_experiments

        units = read_experiments(experiments)
    if isinstance(targets, (str, Path)):  # one file or ID, not its characters
        targets = [targets]
    if units is not None:
        targets = list(targets) or experiment_targets(units)

    out_dir = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="foldpath-compare-"))
    try:
        rows = compare_proteins(list(targets), _params(params, overrides), starts=starts,
                                out=out_dir, workers=workers, units=units)
    finally:
        if out is None:
            shutil.rmtree(out_dir, ignore_errors=True)
    return pd.DataFrame([r.__dict__ for r in rows])
