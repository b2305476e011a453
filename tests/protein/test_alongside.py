"""The forward flow and the unfolding side by side: the same pathway as one after the other,
the unfolding's lines after the forward flow's, the unfolding stopped when it is not needed."""

import threading
from types import SimpleNamespace

import pytest

from foldpath.protein import fold
from foldpath.protein.alongside import side_by_side
from foldpath.protein.params import FoldParams


class _Fake:
    """A forward flow that ends with ``status`` once the unfolding has said its first line (or
    at once), and an unfolding that says lines until stopped or done."""

    def __init__(self, status, wait_for_unfolding):
        self.status, self.wait = status, wait_for_unfolding
        self.first_line = threading.Event()
        self.controls = []

    def forward(self, control):
        if control is not None:
            control._state[0]["work"] = 10  # what a kernel would write
        if self.wait:
            assert self.first_line.wait(10)
        return SimpleNamespace(status=self.status)

    def unfolding(self, control, said):
        self.controls.append(control)
        said("phase 1")
        self.first_line.set()
        for _ in range(200):  # until stopped, like a kernel run checking its state
            if control is not None and control.stopped:
                return "stopped"
            threading.Event().wait(0.005)
        said("phase 2")
        return "unfolded"


def test_unfolding_lines_follow_the_forward_line():
    fake, lines = _Fake("max_steps", wait_for_unfolding=True), []
    run, unfolded = side_by_side(fake.forward, fake.unfolding, 0, lines.append,
                                 ended=lambda run: lines.append("forward ended"))
    assert run.status == "max_steps" and unfolded == "unfolded"
    assert lines == ["forward ended", "phase 1", "phase 2"]


def test_converged_forward_stops_the_unfolding():
    fake, lines = _Fake("converged", wait_for_unfolding=True), []
    run, unfolded = side_by_side(fake.forward, fake.unfolding, 0, lines.append,
                                 ended=lambda run: lines.append("forward ended"))
    assert unfolded is None and fake.controls[0].stopped
    assert lines == []  # nothing of an unfolding that is dropped


def test_unfolding_waits_for_the_forward_work():
    fake = _Fake("converged", wait_for_unfolding=False)
    run, unfolded = side_by_side(fake.forward, fake.unfolding, 11, lambda line: None)
    assert unfolded is None and fake.controls == []  # 10 work steps < 11: never started


def test_sequential_runs_unfolding_after_forward():
    fake, lines = _Fake("stalled", wait_for_unfolding=False), []
    run, unfolded = side_by_side(fake.forward, fake.unfolding, -1, lines.append,
                                 ended=lambda run: lines.append("forward ended"))
    assert unfolded == "unfolded" and fake.controls == [None]
    assert lines == ["forward ended", "phase 1", "phase 2"]


def test_errors_of_the_unfolding_reach_the_caller():
    def unfolding(control, said):
        raise RuntimeError("unfolding failed")

    with pytest.raises(RuntimeError, match="unfolding failed"):
        side_by_side(lambda c: SimpleNamespace(status="max_steps"), unfolding, 0, print)


def test_fold_is_the_same_whenever_the_unfolding_starts(chains):
    ch = chains("1TEN")  # a forward flow cut short: the pathway is the reversed unfolding
    base = dict(max_steps=150, unfold_work=4000)
    results = [fold(ch, FoldParams(**base, unfold_alongside=a)) for a in (-1, 0, 60)]
    ref = results[0]
    assert ref.route["kind"] == "reversed-unfolding"
    for r in results[1:]:
        assert r.route == ref.route and r.sequence == ref.sequence
        assert (r.run.frames == ref.run.frames).all()
        assert (r.run.first_step == ref.run.first_step).all()


def test_errors_of_a_dropped_unfolding_do_not_fail_a_converged_fold():
    started = threading.Event()

    def forward(control):
        assert started.wait(10)  # the unfolding has started (and is about to fail)
        threading.Event().wait(0.05)
        return SimpleNamespace(status="converged")

    def unfolding(control, said):
        started.set()
        raise RuntimeError("unfolding failed")

    run, unfolded = side_by_side(forward, unfolding, 0, print)
    assert run.status == "converged" and unfolded is None
