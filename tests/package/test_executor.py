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
    """Start 0 fails at once; start 1 writes its worker's pid and sleeps for a minute."""
    if i == 0:
        raise ValueError("start 0 is bad")
    with open(os.path.join(folder, "sleeper.pid"), "w") as fh:
        fh.write(str(os.getpid()))
    time.sleep(60)
    return i, f"{i},{i * i}\n"


def test_a_failing_start_ends_the_pool_without_waiting_for_the_others(tmp_path):
    """The error reaches the caller while the other worker is still busy, and that worker is
    terminated, not left running (a plain pool shutdown would wait out its minute)."""
    t0 = time.monotonic()
    with pytest.raises(ValueError, match="start 0 is bad"):
        run_indexed(fail_or_sleep, (str(tmp_path),), 2, tmp_path / "rows.csv", "i,sq\n",
                    workers=2, progress=False)
    assert time.monotonic() - t0 < 45
    pid_file = tmp_path / "sleeper.pid"
    for _ in range(100):  # the sleeper may still be starting when start 0 fails
        if pid_file.exists() and pid_file.read_text():
            break
        time.sleep(0.1)
    if pid_file.exists():
        pid = int(pid_file.read_text())
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
