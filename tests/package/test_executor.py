"""The local pool: one worker per core this process may use, and it survives a worker that dies
(its unfinished indices run again in a fresh pool and the rows equal an uninterrupted run's)."""

import os
import signal
import time

import pytest

from foldpath.executor import run_indexed


def square_or_die(marker, i):
    """i² as a CSV line; the first call for i = 3 kills its own worker (as a segfault would)."""
    if i == 3 and not os.path.exists(marker):
        open(marker, "w").close()
        os.kill(os.getpid(), signal.SIGKILL)
    return i, f"{i},{i * i}\n"


def test_a_dead_worker_is_replaced_and_its_starts_rerun(tmp_path, capsys):
    out = tmp_path / "rows.csv"
    rows = run_indexed(square_or_die, (str(tmp_path / "died"),), 12, out, "i,sq\n", workers=2,
                       progress=False)
    assert (tmp_path / "died").exists()  # a worker did die
    assert sorted(rows) == list(range(12))
    assert out.read_text() == "i,sq\n" + "".join(f"{i},{i * i}\n" for i in range(12))
    assert "worker process died" in capsys.readouterr().err
    ref = run_indexed(square_or_die, (str(tmp_path / "died"),), 12, tmp_path / "ref.csv", "i,sq\n",
                      workers=1, progress=False)
    assert ref == rows


def _square(i):
    return i, f"{i},{i * i}\n"


@pytest.mark.parametrize("usable", [1, 3])
def test_the_default_pool_has_one_worker_per_usable_core(tmp_path, monkeypatch, usable):
    """Sized by the cores this process may use (affinity, cgroup quota), not os.cpu_count()."""
    import foldpath.core.cpus as cpus
    import foldpath.executor as executor

    monkeypatch.setattr(cpus, "cores", lambda: usable)
    monkeypatch.setattr(os, "cpu_count", lambda: 64)
    monkeypatch.setattr("foldpath.core.integrate.compile_drivers", lambda: None)
    pools = []

    def serial_pool(fn, shared, todo, workers, rows, record):
        pools.append(workers)
        record([fn(*shared, i) for i in todo])

    monkeypatch.setattr(executor, "_run_pool", serial_pool)
    rows = run_indexed(_square, (), 5, tmp_path / "rows.csv", "i,sq\n", progress=False)
    assert sorted(rows) == list(range(5))
    assert pools == ([] if usable == 1 else [usable])


def fail_or_sleep(folder, i):
    """Start 1 writes its worker's pid and sleeps for a minute; start 0 fails once it has."""
    pid_file = os.path.join(folder, "sleeper.pid")
    if i == 0:
        for _ in range(600):
            if os.path.exists(pid_file):
                break
            time.sleep(0.05)
        raise ValueError("start 0 is bad")
    with open(pid_file + ".tmp", "w") as fh:
        fh.write(str(os.getpid()))
    os.replace(pid_file + ".tmp", pid_file)
    time.sleep(60)
    return i, f"{i},{i * i}\n"


def test_a_failing_start_ends_the_pool_without_waiting_for_the_others(tmp_path, monkeypatch):
    """The error reaches the caller while the other worker is still busy, and that worker is
    terminated, not left running (a plain pool shutdown would wait out its minute)."""
    monkeypatch.setattr("foldpath.core.integrate.compile_drivers", lambda: None)
    t0 = time.monotonic()
    with pytest.raises(ValueError, match="start 0 is bad"):
        run_indexed(fail_or_sleep, (str(tmp_path),), 2, tmp_path / "rows.csv", "i,sq\n",
                    workers=2, progress=False)
    assert time.monotonic() - t0 < 45
    pid = int((tmp_path / "sleeper.pid").read_text())  # start 1 was running
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def always_die(i):
    os.kill(os.getpid(), signal.SIGKILL)


def test_a_pool_that_keeps_breaking_is_one_error_saying_what_to_do(tmp_path, monkeypatch):
    from foldpath.errors import RunError

    monkeypatch.setattr("foldpath.core.integrate.compile_drivers", lambda: None)
    with pytest.raises(RunError, match=r"died in 4 pools in a row, 3 start\(s\) not run"):
        run_indexed(always_die, (), 3, tmp_path / "rows.csv", "i,sq\n", workers=2,
                    progress=False)


def test_a_failed_run_removes_only_what_it_made(tmp_path):
    """The new folder and its new, empty parents go; a parent another run writes in stays, and
    so does a folder that existed before."""
    from foldpath.executor import new_folder

    runs = tmp_path / "runs"
    with pytest.raises(KeyError):
        with new_folder(runs / "a", "rows.csv"):
            (runs / "a").mkdir(parents=True)
            (runs / "a" / "rows.csv").write_text("i,sq\n")  # the header, no finished row
            (runs / "b").mkdir()  # another run's folder, begun meanwhile
            (runs / "b" / "rows.csv").write_text("i,sq\n0,0\n")
            raise KeyError("interrupted")
    assert not (runs / "a").exists() and (runs / "b" / "rows.csv").exists()
    with pytest.raises(KeyError):
        with new_folder(tmp_path / "x" / ".." / "y", "rows.csv"):
            (tmp_path / "y").mkdir()
            raise KeyError("interrupted")
    assert not (tmp_path / "y").exists() and not (tmp_path / "x").exists()
    kept = tmp_path / "kept"
    kept.mkdir()
    with pytest.raises(KeyError):
        with new_folder(kept, "rows.csv"):
            (kept / "rows.csv").write_text("i,sq\n")
            raise KeyError("interrupted")
    assert (kept / "rows.csv").exists()
    with pytest.raises(KeyError):
        with new_folder(tmp_path / "done", "rows.csv"):
            (tmp_path / "done").mkdir()
            (tmp_path / "done" / "rows.csv").write_text("i,sq\n0,0\n")  # one finished row
            raise KeyError("interrupted")
    assert (tmp_path / "done" / "rows.csv").exists()  # resumable: kept


def test_rows_beyond_this_run_are_refused_not_counted(tmp_path):
    """A folder of 5 finished indices asked for 3: refused (nothing dropped, nothing counted);
    a negative index is damage."""
    from foldpath.errors import ParameterError

    out = tmp_path / "rows.csv"
    run_indexed(_square, (), 5, out, "i,sq\n", workers=1, progress=False)
    before = out.read_text()
    with pytest.raises(ParameterError, match=r"2 row\(s\) beyond the 3 asked for now .*at least 5"):
        run_indexed(_square, (), 3, out, "i,sq\n", workers=1, progress=False)
    assert out.read_text() == before
    out.write_text("i,sq\n-1,1\n0,0\n")
    with pytest.raises(ParameterError, match="index -1: it is damaged"):
        run_indexed(_square, (), 3, out, "i,sq\n", workers=1, progress=False)


def test_an_identity_written_with_infinity_still_matches(tmp_path):
    """An experiment.json of an earlier version holds Python's Infinity; the same parameters
    resume it (and a new one holds the text "inf")."""
    import json
    import math

    from foldpath.executor import check_identity

    old = tmp_path / "old"
    old.mkdir()
    (old / "experiment.json").write_text(json.dumps({"values": [15.0, math.inf]}))
    check_identity(old, {"values": (15.0, math.inf)}, "experiment.json")  # no error
    check_identity(tmp_path / "new", {"values": (15.0, math.inf)}, "experiment.json")
    assert json.loads((tmp_path / "new" / "experiment.json").read_text()) == {"values": [15.0, "inf"]}
