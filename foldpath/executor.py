"""Resumable, parallel execution of indexed tasks into one CSV (used by batches and experiments).

Tasks are independent and indexed 0…N−1; a task function returns ``(index, csv_line)``. Every
finished line is appended and flushed (with fsync) as a whole, so a kill at any moment leaves a
readable file; a torn last line is dropped on resume and only missing indices run again. The
folder's ``identity`` (every parameter that fixes the results) is stored in a JSON file and a
rerun with another identity is refused. When all indices are present the CSV is rewritten sorted
by index. Local processes by default, a Dask cluster when a client or scheduler is given; results
never depend on the worker count because every task draws from its own seed.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context
from pathlib import Path
from typing import Callable

from .errors import ParameterError, RunError
from .files import exclusive_beside

__all__ = ["run_indexed", "read_rows", "check_rows", "check_identity", "new_folder"]


def read_rows(path: Path, header: str) -> tuple[dict[int, str], int]:
    """Whole rows by index (first field), and the byte length of the valid part of the file."""
    rows: dict[int, str] = {}
    if not path.exists():
        return rows, 0
    text = path.read_bytes().decode("utf-8", errors="replace")
    if not text.startswith(header):
        raise ParameterError(f"{path} has another header: it was not written by this run")
    valid = len(header.encode())
    n_fields = header.count(",") + 1
    for line in text[len(header):].splitlines(keepends=True):
        if not line.endswith("\n") or line.count(",") + 1 != n_fields:
            break  # a torn last line (killed mid-write)
        try:
            rows[int(line.split(",", 1)[0])] = line
        except ValueError:
            break
        valid += len(line.encode())
    return rows, valid


def _plain(v):
    """``v`` as strict JSON holds it: a non-finite number as the text "inf", "-inf" or "nan"
    (JSON has none, and other tools refuse Python's Infinity)."""
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def check_rows(path: Path, header: str, n: int) -> tuple[dict[int, str], int]:
    """:func:`read_rows` of a CSV a run of ``n`` indices resumes; an error when it holds rows
    beyond them (an earlier, larger run's: never dropped, never counted in this one) or a
    negative index (damage). Callers with work before the run check this first."""
    rows, valid = read_rows(path, header)
    beyond = sorted(i for i in rows if not 0 <= i < n)
    if beyond and beyond[0] < 0:
        raise ParameterError(f"{path} holds a row with index {beyond[0]}: it is damaged")
    if beyond:
        raise ParameterError(f"{path} holds {len(beyond)} row(s) beyond the {n} asked for now "
                             f"(up to index {beyond[-1]}): ask for at least {beyond[-1] + 1} "
                             "(e.g. --starts) or use another --out")
    return rows, valid


def check_identity(out: Path, ident: dict, name: str = "batch.json") -> None:
    """Store ``ident`` (every parameter that fixes the results) in ``out/name``, or, when it is
    there, refuse another."""
    f = out / name
    ident = json.loads(json.dumps(_plain(ident)))  # as it reads back: tuples are lists
    if f.exists():
        try:
            old = json.loads(f.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError):
            old = None
        if not isinstance(old, dict):
            raise ParameterError(f"{f} is damaged; remove the folder or use another --out")
        old = _plain(old)  # one written before non-finite values were stored as text
        diff = sorted(k for k in set(old) | set(ident) if old.get(k) != ident.get(k))
        if diff:
            raise ParameterError(
                f"{out} holds results made with other parameters (differs in: {', '.join(diff)}); "
                "use another --out"
            )
    else:
        out.mkdir(parents=True, exist_ok=True)
        with exclusive_beside(f) as tmp:
            tmp.write_text(json.dumps(ident, indent=2, allow_nan=False) + "\n")


@contextlib.contextmanager
def new_folder(out: Path, table: str):
    """Within the block, a run into ``out``: when the block fails and ``out`` did not exist before
    it, and its ``table`` CSV holds no finished row, ``out`` is removed again, and the parents
    it made while they are empty (a batch whose Dask scheduler cannot be reached leaves nothing
    behind; another run's folder beside it is never touched). A folder that existed, or holds
    finished rows (which a rerun resumes from), is kept."""
    out = Path(os.path.abspath(out))  # as check_folder_path reads it: "x/../y" is y
    made = []  # the folders this run creates: out, and its parents that are missing
    for d in [out, *out.parents]:
        if d.exists():
            break
        made.append(d)
    try:
        yield
    except BaseException:
        if made and out.is_dir():
            try:
                done = bool(read_rows(out / table, _header(out / table))[0])
            except (OSError, ParameterError):
                done = False
            if not done:
                shutil.rmtree(out, ignore_errors=True)
                for d in made[1:]:  # a parent only while empty: another run may write there
                    try:
                        d.rmdir()
                    except OSError:
                        break
        raise


def _header(path: Path) -> str:
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            return fh.readline()
    except FileNotFoundError:
        return ""


def _chunks(todo: list[int], workers: int, most: int = 25) -> list[list[int]]:
    size = max(1, min(most, math.ceil(len(todo) / max(1, workers * 4))))
    return [todo[i : i + size] for i in range(0, len(todo), size)]


def _run_chunk(fn, shared, indices):
    return [fn(*shared, i) for i in indices]


def run_indexed(
    fn: Callable,
    shared: tuple,
    n: int,
    path: Path,
    header: str,
    workers: int | None = None,
    client=None,
    scheduler: str | None = None,
    progress: bool = True,
    desc: str = "running",
    warm: Callable[[], object] | None = None,
) -> dict[int, str]:
    """Run ``fn(*shared, i)`` for every missing i < n, appending to ``path``; returns all rows.

    Before worker processes start, ``warm()`` compiles (or loads) in this process every numba
    specialization ``fn`` can compile, so that workers only load them from the disk cache
    (``core.integrate.compile_drivers`` says why they must not compile at once). By default
    ``compile_drivers()``: every specialization of the chain driver and of the free bodies."""
    rows, valid = check_rows(path, header, n)
    if not path.exists():
        path.write_text(header)
    elif valid < path.stat().st_size:
        with open(path, "r+b") as fh:
            fh.truncate(valid)
    todo = [i for i in range(n) if i not in rows]
    if not workers:
        from .core.cpus import cores  # those this process may use, not the machine's count

        workers = cores()
    workers = max(1, workers)
    bar = _progress(len(todo), progress, desc)
    with open(path, "a") as fh:
        def record(results):
            for i, line in results:
                rows[i] = line
                fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
            bar.update(len(results))

        if todo and (workers > 1 or client is not None or scheduler):
            if warm is None:
                from .core.integrate import compile_drivers

                warm = compile_drivers
            warm()
        if todo and (client is not None or scheduler):
            _run_dask(client, scheduler, fn, shared, _chunks(todo, workers), record)
        elif todo and workers == 1:
            for chunk in _chunks(todo, 1):
                record(_run_chunk(fn, shared, chunk))
        elif todo:
            _run_pool(fn, shared, todo, workers, rows, record)
    bar.close()
    if all(i in rows for i in range(n)):
        with exclusive_beside(path) as tmp, open(tmp, "w") as fh:
            fh.write(header)
            for i in sorted(rows):
                fh.write(rows[i])
    return rows


POOL_RETRIES = 3  # fresh pools after a worker died, before the batch gives up


def _run_pool(fn, shared, todo, workers, rows, record) -> None:
    """The missing starts on local worker processes; a pool whose worker died is replaced and the
    starts it had not returned are run again (each start is a pure function of its index, so the
    rows are the same as an uninterrupted run's).

    Workers are fresh interpreters, not forks (a fork of a process whose OpenMP threads ran the
    parallel pair loop is not safe). A worker that dies anyway (killed, out of memory) is
    reported on stderr and its starts are retried.
    """
    for attempt in range(POOL_RETRIES + 1):
        left = [i for i in todo if i not in rows]
        if not left:
            return
        ex = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"))
        try:
            futs = [ex.submit(_run_chunk, fn, shared, c) for c in _chunks(left, workers)]
            for f in as_completed(futs):
                record(f.result())
            ex.shutdown(wait=True)
            return
        except BrokenProcessPool as e:
            ex.shutdown(wait=True)
            missing = sum(i not in rows for i in todo)
            if not missing:
                return
            if attempt == POOL_RETRIES:
                raise RunError(
                    f"worker processes died in {POOL_RETRIES + 1} pools in a row, {missing} "
                    "start(s) not run (killed, or out of memory; a script that starts a pool "
                    "needs the `if __name__ == \"__main__\":` guard, as its workers import it); "
                    "run it again to do only the missing starts") from e
            print(f"foldpath: a worker process died; running its {missing} unfinished start(s) "
                  f"again in a fresh pool", file=sys.stderr, flush=True)
        except BaseException:
            _stop(ex)  # interrupted (Ctrl-C, a task's error): the workers' starts are not waited for
            raise


def _stop(ex: ProcessPoolExecutor) -> None:
    """End a pool now: queued tasks cancelled, running workers terminated and reaped (a plain
    ``shutdown`` would wait for every running start to finish)."""
    procs = list((getattr(ex, "_processes", None) or {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(10)


def _run_dask(client, scheduler, fn, shared, chunks, record) -> None:
    try:
        from dask.distributed import Client, as_completed as dask_completed
    except ImportError:
        raise ParameterError("--scheduler needs dask[distributed]: pip install 'foldpath[dask]'")
    own = None
    if client is None:
        try:
            own = client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError, ValueError) as e:  # ValueError: not an address
            raise ParameterError(f"cannot connect to the Dask scheduler {scheduler} ({e})")
    try:
        shared_f = client.scatter(list(shared), broadcast=True)
        futs = [client.submit(_run_chunk, fn, shared_f, c, pure=False) for c in chunks]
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


def _progress(total: int, enabled: bool, desc: str):
    if not enabled or not sys.stderr.isatty() or total == 0:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, unit="run", file=sys.stderr, desc=desc)
