"""Robot experiments as in-memory results: DataFrames back instead of a folder to read.

``experiment(spec)`` runs a Ch. 2 sweep (:class:`ExperimentSpec`), ``chain_experiment(spec)`` a
Ch. 3 sweep (:class:`ChainExperimentSpec`); both resume into ``out`` when it is given, and run in a
temporary folder otherwise. The result is the same for any ``workers`` (tested).
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

__all__ = ["ExperimentResult", "experiment", "chain_experiment", "read_experiment"]


class ExperimentResult:
    """``runs``: one row per run (DataFrame); ``summary``: mean and spread per swept value."""

    def __init__(self, runs, summary, folder: Path | None):
        self.runs = runs
        self.summary = summary
        self.folder = folder

    def __repr__(self) -> str:
        return f"<ExperimentResult {len(self.runs)} runs, {len(self.summary)} swept values>"


def read_experiment(folder) -> ExperimentResult:
    """An experiment folder (runs.csv, summary.csv) read back."""
    import pandas as pd

    folder = Path(folder)
    return ExperimentResult(pd.read_csv(folder / "runs.csv"), pd.read_csv(folder / "summary.csv"),
                            folder)


def _run(runner, spec, out, **kw) -> ExperimentResult:
    if out is not None:
        return read_experiment(runner(spec, Path(out), **kw))
    tmp = Path(tempfile.mkdtemp(prefix="foldpath-robots-"))
    try:
        res = read_experiment(runner(spec, tmp / "run", **kw))
        res.folder = None
        return res
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def experiment(spec, out=None, workers=None, client=None, scheduler=None, progress=False):
    """A Ch. 2 sweep of independent robots (``ExperimentSpec``) → :class:`ExperimentResult`."""
    from .independent import run_experiment

    return _run(run_experiment, spec, out, workers=workers, client=client, scheduler=scheduler,
                progress=progress)


def chain_experiment(spec, out=None, workers=None, client=None, scheduler=None, progress=False):
    """A Ch. 3 sweep of robot chains (``ChainExperimentSpec``) → :class:`ExperimentResult`."""
    from .chain import run_chain_experiment

    return _run(run_chain_experiment, spec, out, workers=workers, client=client,
                scheduler=scheduler, progress=progress)
