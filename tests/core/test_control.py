"""RunControl: a run read and stopped from another thread, and its pair loop's threads changed
while it goes on, leaves the path it took unchanged (compared with an uncontrolled run)."""

import threading
import time

import numpy as np

from foldpath.core import StepRule
from foldpath.core.integrate import PARALLEL_FROM, RunControl, run_chain
from foldpath.protein import extended_start, native_contacts
from foldpath.protein.synthetic import helix_bundle


def _bundle(p):
    ch = helix_bundle(p, seed=0)
    return (extended_start(ch), ch.torsions, ch.lengths, np.full(p, 1.5),
            native_contacts(ch.coords, 7.0, 3))


def _run(args, max_steps, control=None):
    w0, goal, lengths, radii, contacts = args
    return run_chain(w0, goal, lengths, radii, contacts=contacts, control=control,
                     rule=StepRule(bead_cap=1.0, max_steps=max_steps))


def test_stopped_run_ends_cancelled_on_the_same_path():
    args = _bundle(PARALLEL_FROM)
    ctl = RunControl()
    out = {}
    worker = threading.Thread(target=lambda: out.setdefault("run", _run(args, 4000, ctl)))
    worker.start()
    end = time.monotonic() + 120
    while ctl.work < 20 and worker.is_alive() and time.monotonic() < end:  # read while it runs
        time.sleep(0.005)
    ctl.stop()
    worker.join()
    run = out["run"]
    assert run.status == "cancelled"
    assert 20 <= run.steps < 4000 and ctl.work == run.work_steps
    ref = _run(args, run.steps)  # the same number of steps, never stopped
    assert ref.status == "max_steps" and ref.steps == run.steps
    np.testing.assert_array_equal(run.frames, ref.frames)
    np.testing.assert_array_equal(run.first_step, ref.first_step)


def test_a_stopped_control_stops_later_runs_at_once():
    args = _bundle(40)
    ctl = RunControl()
    ctl.stop()
    run = _run(args, 500, ctl)
    assert run.status == "cancelled" and run.steps == 0


def test_pair_loop_threads_changed_mid_run_leave_the_path_bitwise_equal():
    args = _bundle(PARALLEL_FROM)  # the parallel pair loop
    ref = _run(args, 300)
    ctl = RunControl()
    out = {}
    worker = threading.Thread(target=lambda: out.setdefault("run", _run(args, 300, ctl)))
    worker.start()
    for n in (1, 2, 1):
        seen = ctl.work
        end = time.monotonic() + 60
        while ctl.work < seen + 30 and worker.is_alive() and time.monotonic() < end:
            time.sleep(0.002)
        ctl.set_threads(n)
    worker.join()
    run = out["run"]
    assert run.steps == ref.steps
    np.testing.assert_array_equal(run.frames, ref.frames)
    np.testing.assert_array_equal(run.series["gamma"], ref.series["gamma"])
