"""Statistical runs over perturbed starts (thesis Ch. 4.4.4): local processes or a Dask cluster.

Every finished start is appended to ``DIR/starts.csv`` as one whole, flushed row, so a kill at any
moment leaves a readable file (a torn last line is dropped on resume). Rerunning the same command
does only the missing starts; a folder made with other parameters is refused. When every start
is done the file is rewritten sorted by start index and the statistics are written beside it.
"""

from __future__ import annotations

import hashlib
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.integrate import PARALLEL_FROM, REAL_TYPES, is_whole, tiny_chain
from ..errors import ParameterError
from ..executor import check_identity, check_rows, new_folder, read_rows, run_indexed
from .contacts import first_reach
from .fold import FoldParams, fold, warm_up
from .reverse import warm_up_unfolding
from .starts import perturbed_start, start_pool
from .structure import SSE, Chain

__all__ = ["BatchSpec", "run_batch", "refold_start", "batch_columns", "read_rows", "DEFAULT_MAGNITUDE"]

DEFAULT_MAGNITUDE = 4 * math.pi  # method §5: gives Table 4.3's two sequences for protein A
MAX_STARTS = 10_000_000  # the starts of one batch
FIXED_COLUMNS = ["start", "seed", "pool_index", "n_perturbed", "start_gamma", "tries", "steps",
                 "status", "final_rmsd", "n_escapes", "sequence", "reason"]
# after the t_<element> columns: the step at which Q first reached 0.5 (method's formation
# profile) and every native contact's first-formation step (−1: never), space-separated, in
# the order of the reference fold's contacts.csv; they give unit times and profiles per start
TAIL_COLUMNS = ["q50_step", "first_steps", "route"]


@dataclass(frozen=True)
class BatchSpec:
    """A batch: ``starts`` perturbed starts of total magnitude ``magnitude`` (radians) drawn
    from the first ``pool_fraction`` of the extended run, folded with ``params``."""

    starts: int = 250
    seed: int = 0
    magnitude: float = DEFAULT_MAGNITUDE
    params: FoldParams = FoldParams()
    pool_fraction: float = 0.4

    def __post_init__(self):
        if not is_whole(self.starts):
            raise ParameterError(f"starts must be a whole number, not {self.starts!r}")
        if not (is_whole(self.seed) and 0 <= self.seed < 2**63):
            raise ParameterError(f"seed must be a whole number ≥ 0, not {self.seed!r}")
        if not isinstance(self.magnitude, REAL_TYPES):
            raise ParameterError(f"magnitude must be a number of radians, not {self.magnitude!r}")
        if not 1 <= self.starts <= MAX_STARTS:
            raise ParameterError(f"--starts must lie in 1…{MAX_STARTS:,} (a batch holds its "
                                 f"starts' indices in memory), not {self.starts}")
        if not (0 < self.pool_fraction <= 1):
            raise ParameterError("pool fraction must lie in (0, 1]")
        if not (self.magnitude >= 0 and math.isfinite(self.magnitude)):
            raise ParameterError("--magnitude must be a finite number ≥ 0")


def element_keys(chain: Chain) -> list[str]:
    names = [s.name for s in chain.sses]
    return [names[a] if a == b else f"{names[a]}-{names[b]}"
            for a in range(len(names)) for b in range(a, len(names))]


def batch_columns(chain: Chain) -> list[str]:
    return FIXED_COLUMNS + [f"t_{k}" for k in element_keys(chain)] + TAIL_COLUMNS


def identity(chain: Chain, spec: BatchSpec) -> dict:
    """Everything that fixes the results except the number of starts."""
    from ..meta import versions

    h = hashlib.sha256(np.ascontiguousarray(chain.coords).tobytes()).hexdigest()[:16]
    return {
        "pdb": chain.pdb_id,
        "chain": chain.chain_id,
        "model": chain.model,
        "residues": [chain.residue_ids[0], chain.residue_ids[-1]],
        "coords_sha256": h,
        "elements": {s.name: [s.start, s.end] for s in chain.sses},
        "seed": spec.seed,
        "magnitude": spec.magnitude,
        "pool_fraction": spec.pool_fraction,
        "parameters": spec.params.as_dict(),
        "foldpath": versions()["foldpath"],
    }


def _fmt(v, spec="{:.6f}"):
    return "" if v is None or not math.isfinite(v) else spec.format(v)


def run_start(chain: Chain, params: FoldParams, pool: np.ndarray, seed: int, magnitude: float,
              keys: list[str], index: int) -> tuple[int, str]:
    """Fold start ``index``; returns (index, CSV row). Never raises for a failed fold."""
    from dataclasses import replace

    try:
        st = perturbed_start(pool, chain.torsions, chain.lengths, params.radius, magnitude, seed,
                             index, params.beta_separation)
    except Exception as e:  # noqa: BLE001 - recorded, never stops the batch
        cells = [str(index), "", "", "", "", "", "", "error", "", "", "", _clean(e)]
        return index, ",".join(cells + [""] * (len(keys) + len(TAIL_COLUMNS))) + "\n"
    try:
        # one start, one core: the batch's workers share the cores out among themselves, so the
        # fallback's unfolding runs after the forward flow (the pathway is the same either way)
        with warnings.catch_warnings():  # the reference fold's notes, said once by the batch
            warnings.simplefilter("ignore")
            res = fold(chain, replace(params, seed=st.seed, frame_stride=max(params.max_steps, 1),
                                      unfold_alongside=-1),
                       start=st.w, start_label=f"perturbed:{index}")
        table = res.table_dict()
        status, reason = res.status, ""
        cells = [str(index), str(st.seed), str(st.pool_index), str(st.n_perturbed),
                 _fmt(st.gamma, "{:.4f}"), str(st.tries), str(res.steps), status,
                 _fmt(res.final_rmsd), str(sum(e["accepted"] for e in res.run.escapes)),
                 " ".join(res.sequence), reason]
        cells += [_fmt(table.get(k), "{:.3f}") for k in keys]
        cells += [str(first_reach(res.run.series["Q"], 0.5)),
                  " ".join(str(int(v)) for v in res.run.first_step), res.route["kind"]]
    except Exception as e:  # noqa: BLE001 - a numerical failure is a result, not a crash
        cells = [str(index), str(st.seed), str(st.pool_index), str(st.n_perturbed),
                 _fmt(st.gamma, "{:.4f}"), str(st.tries), "", "error", "", "", "", _clean(e)]
        cells += [""] * (len(keys) + len(TAIL_COLUMNS))
    return index, ",".join(cells) + "\n"


def _clean(e: Exception) -> str:
    return f"{type(e).__name__}: {e}".replace(",", ";").replace("\n", " ")[:200]


def run_batch(
    chain: Chain,
    spec: BatchSpec,
    out: str | Path,
    workers: int | None = None,
    client=None,
    scheduler: str | None = None,
    progress: bool = True,
    figures=None,
) -> Path:
    """Run (or resume) a batch into ``out``; returns the folder. See module docstring.
    ``figures(folder)``, if given, draws the batch's figures once its statistics are written
    (the CLI and the API pass ``foldpath.plot.write_batch_figures``)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"{out} exists and is not a folder")
    ident = identity(chain, spec)
    if out.exists() and (out / "starts.csv").exists() and not (out / "batch.json").exists():
        raise ParameterError(f"{out} holds a starts.csv without batch.json; use another --out")
    if (out / "starts.csv").exists():  # a resume that cannot go on: said before the folds
        check_rows(out / "starts.csv", ",".join(batch_columns(chain)) + "\n", spec.starts)
    # the reference run and its pool are deterministic: computed once, shipped to the workers
    from dataclasses import replace

    ref = fold(chain, replace(spec.params, frame_stride=1))
    pool = start_pool(ref.run.frames, ref.run.frame_steps, ref.run.steps, spec.pool_fraction)
    keys = element_keys(chain)
    header = ",".join(batch_columns(chain)) + "\n"
    path = out / "starts.csv"
    with new_folder(out, "starts.csv"):
        check_identity(out, ident)
        rows = run_indexed(run_start, (chain, spec.params, pool, spec.seed, spec.magnitude, keys),
                           spec.starts, path, header, workers=workers, client=client,
                           scheduler=scheduler, progress=progress, desc="folding",
                           warm=lambda: warm_workers(chain, spec.params))
    if all(i in rows for i in range(spec.starts)):  # complete: the statistics
        from .stats import write_stats

        write_stats(out, chain=chain, ident=ident, reference=ref)
        if figures is not None:
            figures(out)
    return out


def warm_workers(chain: Chain, params: FoldParams) -> None:
    """Compile (or load) here every kernel specialization a start's fold of ``chain`` under
    ``params`` can compile, before the workers start (``executor.run_indexed``): the driver of
    the chain's length (the reference fold, which runs first with the same parameters, compiled
    it and the contact tier's, so this loads) and, with the fallback on, the unfolding's own
    kernels. Not the robots' or other lengths' drivers, which no start uses."""
    warm_up(blocks=chain.n_residues >= PARALLEL_FROM)
    if params.fallback == "unfold":
        warm_up_unfolding(*tiny_chain())


def refold_start(chain: Chain, ident: dict, index: int, frame_stride: int = 0):
    """Fold start ``index`` of the batch whose batch.json is ``ident`` again, keeping its frames
    (a batch stores none): the same start and the same seed as in the batch, so the same path
    (``BatchResult.path``). ``chain`` must be the batch's chain (its coordinates' hash is checked);
    its elements are set to the batch's."""
    from dataclasses import fields, replace

    h = hashlib.sha256(np.ascontiguousarray(chain.coords).tobytes()).hexdigest()[:16]
    if h != ident["coords_sha256"]:
        raise ParameterError(f"this chain is not the batch's ({ident['pdb']} chain {ident['chain']}, "
                             f"residues {'-'.join(ident['residues'])}): its coordinates differ",
                             chain.source)
    n = ident.get("starts")
    if index < 0 or (n is not None and index >= n):
        raise ParameterError(f"no start {index} in this batch")
    chain = chain.with_sses([SSE(k, int(a), int(b)) for k, (a, b) in ident["elements"].items()],
                            chain.sse_source)
    kinds = {f.name: f.default for f in fields(FoldParams)}
    params = FoldParams(**{k: tuple(v) if isinstance(kinds.get(k), tuple) else v
                           for k, v in ident["parameters"].items()})
    ref = fold(chain, replace(params, frame_stride=1))
    pool = start_pool(ref.run.frames, ref.run.frame_steps, ref.run.steps, ident["pool_fraction"])
    st = perturbed_start(pool, chain.torsions, chain.lengths, params.radius, ident["magnitude"],
                         ident["seed"], index, params.beta_separation)
    return fold(chain, replace(params, seed=st.seed, frame_stride=frame_stride),
                start=st.w, start_label=f"perturbed:{index}")
