"""Statistical runs over perturbed starts (thesis Ch. 4.4.4): local processes or a Dask cluster.

Every finished start is appended to ``DIR/starts.csv`` as one whole, flushed row, so a kill at any
moment leaves a readable file (a torn last line is dropped on resume). Rerunning the same command
does only the missing starts; a folder made with other parameters is refused. When every start
is done the file is rewritten sorted by start index and the statistics are written beside it.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .fold import FoldParams, fold
from .starts import perturbed_start, start_pool
from .structure import Chain

__all__ = ["BatchSpec", "run_batch", "batch_columns", "read_starts", "DEFAULT_MAGNITUDE"]

DEFAULT_MAGNITUDE = 4 * math.pi  # SPEC §5: gives Table 4.3's two sequences for protein A
FIXED_COLUMNS = ["start", "seed", "pool_index", "n_perturbed", "start_gamma", "tries", "steps",
                 "status", "final_rmsd", "n_escapes", "sequence", "reason"]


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
        if self.starts < 1:
            raise ParameterError("--starts must be ≥ 1")
        if not (0 < self.pool_fraction <= 1):
            raise ParameterError("pool fraction must lie in (0, 1]")
        if not (self.magnitude >= 0 and math.isfinite(self.magnitude)):
            raise ParameterError("--magnitude must be a finite number ≥ 0")


def element_keys(chain: Chain) -> list[str]:
    names = [s.name for s in chain.sses]
    return [names[a] if a == b else f"{names[a]}-{names[b]}"
            for a in range(len(names)) for b in range(a, len(names))]


def batch_columns(chain: Chain) -> list[str]:
    return FIXED_COLUMNS + [f"t_{k}" for k in element_keys(chain)]


def identity(chain: Chain, spec: BatchSpec) -> dict:
    """Everything that fixes the results except the number of starts."""
    from .output import versions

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
              index: int, keys: list[str]) -> tuple[int, str]:
    """Fold start ``index``; returns (index, CSV row). Never raises for a failed fold."""
    from dataclasses import replace

    try:
        st = perturbed_start(pool, chain.torsions, chain.lengths, params.radius, magnitude, seed,
                             index, params.beta_separation)
    except Exception as e:  # noqa: BLE001 - recorded, never stops the batch
        cells = [str(index), "", "", "", "", "", "", "error", "", "", "", _clean(e)]
        return index, ",".join(cells + [""] * len(keys)) + "\n"
    try:
        res = fold(chain, replace(params, seed=st.seed, frame_stride=max(params.max_steps, 1)),
                   start=st.w, start_label=f"perturbed:{index}")
        table = res.table_dict()
        status, reason = res.status, ""
        cells = [str(index), str(st.seed), str(st.pool_index), str(st.n_perturbed),
                 _fmt(st.gamma, "{:.4f}"), str(st.tries), str(res.steps), status,
                 _fmt(res.final_rmsd), str(sum(e["accepted"] for e in res.run.escapes)),
                 " ".join(res.sequence), reason]
        cells += [_fmt(table.get(k), "{:.3f}") for k in keys]
    except Exception as e:  # noqa: BLE001 - a numerical failure is a result, not a crash
        cells = [str(index), str(st.seed), str(st.pool_index), str(st.n_perturbed),
                 _fmt(st.gamma, "{:.4f}"), str(st.tries), "", "error", "", "", "", _clean(e)]
        cells += [""] * len(keys)
    return index, ",".join(cells) + "\n"


def _clean(e: Exception) -> str:
    return f"{type(e).__name__}: {e}".replace(",", ";").replace("\n", " ")[:200]


def run_chunk(chain, params, pool, seed, magnitude, indices, keys) -> list[tuple[int, str]]:
    return [run_start(chain, params, pool, seed, magnitude, i, keys) for i in indices]


def read_starts(path: Path, header: str) -> tuple[dict[int, str], int]:
    """Whole rows of ``starts.csv`` by start index, and the byte length of the valid part."""
    rows: dict[int, str] = {}
    if not path.exists():
        return rows, 0
    data = path.read_bytes()
    text = data.decode("utf-8", errors="replace")
    if not text.startswith(header):
        raise ParameterError(f"{path} has another header: it was not written by this batch")
    valid = len(header.encode())
    n_fields = header.count(",") + 1
    pos = len(header)
    for line in text[pos:].splitlines(keepends=True):
        if not line.endswith("\n") or line.count(",") + 1 != n_fields:
            break  # a torn last line (killed mid-write)
        try:
            rows[int(line.split(",", 1)[0])] = line
        except ValueError:
            break
        valid += len(line.encode())
    return rows, valid


def _chunks(todo: list[int], workers: int) -> list[list[int]]:
    size = max(1, min(25, math.ceil(len(todo) / max(1, workers * 4))))
    return [todo[i : i + size] for i in range(0, len(todo), size)]


def _check_identity(out: Path, ident: dict) -> None:
    f = out / "batch.json"
    if f.exists():
        try:
            old = json.loads(f.read_text())
        except json.JSONDecodeError:
            raise ParameterError(f"{f} is damaged; remove the folder or use another --out")
        diff = sorted(k for k in set(old) | set(ident) if old.get(k) != ident.get(k))
        if diff:
            raise ParameterError(
                f"{out} holds a batch made with other parameters (differs in: {', '.join(diff)}); "
                "use another --out"
            )
    else:
        out.mkdir(parents=True, exist_ok=True)
        tmp = f.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(ident, indent=2) + "\n")
        os.replace(tmp, f)


def run_batch(
    chain: Chain,
    spec: BatchSpec,
    out: str | Path,
    workers: int | None = None,
    client=None,
    scheduler: str | None = None,
    progress: bool = True,
) -> Path:
    """Run (or resume) a batch into ``out``; returns the folder. See module docstring."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"{out} exists and is not a folder")
    ident = identity(chain, spec)
    if out.exists() and (out / "starts.csv").exists() and not (out / "batch.json").exists():
        raise ParameterError(f"{out} holds a starts.csv without batch.json; use another --out")
    # the reference run and its pool are deterministic: computed once, shipped to the workers
    from dataclasses import replace

    ref = fold(chain, replace(spec.params, frame_stride=1))
    pool = start_pool(ref.run.frames, ref.run.frame_steps, ref.run.steps, spec.pool_fraction)
    _check_identity(out, ident)
    keys = element_keys(chain)
    header = ",".join(batch_columns(chain)) + "\n"
    path = out / "starts.csv"
    rows, valid = read_starts(path, header)
    if not path.exists():
        path.write_text(header)
    elif valid < path.stat().st_size:
        with open(path, "r+b") as fh:
            fh.truncate(valid)
    todo = [i for i in range(spec.starts) if i not in rows]
    workers = max(1, workers or os.cpu_count() or 1)
    bar = _progress(len(todo), progress)
    with open(path, "a") as fh:
        def record(results):
            for i, line in results:
                rows[i] = line
                fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
            bar.update(len(results))

        args = (chain, spec.params, pool, spec.seed, spec.magnitude)
        if todo and (client is not None or scheduler):
            _run_dask(client, scheduler, args, _chunks(todo, workers), keys, record)
        elif todo and workers == 1:
            for chunk in _chunks(todo, 1):
                record(run_chunk(*args, chunk, keys))
        elif todo:
            with ProcessPoolExecutor(max_workers=workers) as ex:
                futs = [ex.submit(run_chunk, *args, chunk, keys) for chunk in _chunks(todo, workers)]
                for f in as_completed(futs):
                    record(f.result())
    bar.close()
    # complete: rewrite sorted by start index, then the statistics
    if all(i in rows for i in range(spec.starts)):
        tmp = path.with_suffix(".csv.tmp")
        with open(tmp, "w") as fh:
            fh.write(header)
            for i in sorted(rows):
                fh.write(rows[i])
        os.replace(tmp, path)
        from .stats import write_stats

        write_stats(out, chain=chain, ident=ident, reference=ref)
    return out


def _run_dask(client, scheduler, args, chunks, keys, record) -> None:
    try:
        from dask.distributed import Client, as_completed as dask_completed
    except ImportError:
        raise ParameterError("--scheduler needs dask[distributed]: pip install 'foldpath[dask]'")
    own = None
    if client is None:
        try:
            own = client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as e:
            raise ParameterError(f"cannot connect to the Dask scheduler {scheduler} ({e})")
    try:
        chain, params, pool, seed, magnitude = args
        c_f, p_f = client.scatter([chain, pool], broadcast=True)
        futs = [client.submit(run_chunk, c_f, params, p_f, seed, magnitude, chunk, keys, pure=False)
                for chunk in chunks]
        for f in dask_completed(futs):
            record(f.result())
    finally:
        if own is not None:
            own.close()


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _progress(total: int, enabled: bool):
    if not enabled or not sys.stderr.isatty() or total == 0:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, unit="start", file=sys.stderr, desc="folding")
