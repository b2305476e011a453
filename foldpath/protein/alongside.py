"""The forward flow and the fallback's unfolding side by side, on two threads.

A forward flow that jams spends its whole budget before the fallback's unfolding (reverse.py)
can start; on a long chain that is half of the fold's time. Here the unfolding starts on a
second thread once the forward flow has spent ``after`` work steps, and runs while the forward
flow goes on. Which pathway a fold reports does not depend on it: the forward flow's when it
converges (the unfolding is then stopped and dropped), else the unfolding's, exactly as when the
two run one after the other. The kernels release the GIL, so the two runs use two cores. Long
chains run the pair loop's blocks on one thread by default, so each run holds one core; a run
that asks for the parallel pair loop uses one thread while both run, and the one left running
gets them all back (the pair loop's sums are bitwise the same for any thread count).
"""

from __future__ import annotations

import threading

import numba

from ..core.integrate import RunControl

__all__ = ["side_by_side"]

POLL_SECONDS = 0.05  # how often the waiting thread reads the forward flow's work counter


class _Relay:
    """Progress lines of the unfolding, held while the forward flow runs (so they follow its
    own line), then passed on as they come."""

    def __init__(self, out):
        self.out, self.held, self.live, self.lock = out, [], False, threading.Lock()

    def __call__(self, line):
        with self.lock:
            if self.live:
                self.out(line)
            else:
                self.held.append(line)

    def release(self):
        with self.lock:
            self.live = True
            for line in self.held:
                self.out(line)
            self.held.clear()


def _converged(run):
    return run.status == "converged"


def side_by_side(forward, unfolding, after, progress, ended=lambda run: None,
                 converged=_converged):
    """Run ``forward`` and, unless it converges, ``unfolding``; return (run, unfolded).

    forward : callable(control) → run, the forward flow (``control`` a :class:`RunControl`
        whose ``work`` the waiting thread reads).
    unfolding : callable(control, progress) → the fallback's result, stopped by ``control``.
    after : work steps of the forward flow after which the unfolding starts alongside it; −1
        runs it only once the forward flow has ended (one after the other, one thread).
    progress : callable(line), handed to ``unfolding``; the lines it says while the forward
        flow still runs are held until that has ended.
    ended : callable(run), called once the forward flow has ended short of converging, before
        any of the unfolding's lines are passed on (the caller's "forward flow ended" line).
    converged : callable(run) → whether the forward flow reached the goal.
    Returns ``unfolded`` None when the forward flow converged, else the unfolding's result.
    Exceptions of the forward flow, and of an unfolding whose result is needed, are raised here.
    """
    cores = numba.get_num_threads()
    if after < 0 or cores < 2:
        run = forward(None)
        if converged(run):
            return run, None
        ended(run)
        return run, unfolding(None, progress)
    fwd_ctl, un_ctl = RunControl(), RunControl()
    done = threading.Event()  # the forward flow has ended
    relay = _Relay(progress)
    lock = threading.Lock()
    out = {}

    def second():
        try:
            while not done.is_set() and fwd_ctl.work < after:
                done.wait(POLL_SECONDS)
            if done.is_set() and out.get("converged"):
                return
            with lock:  # one core each while both run
                if not done.is_set():
                    fwd_ctl.set_threads(1)
                    un_ctl.set_threads(1)
            out["unfolded"] = unfolding(un_ctl, relay)
            with lock:
                if not done.is_set():
                    fwd_ctl.set_threads(cores)
        except BaseException as exc:  # noqa: BLE001 (handed to the caller's thread)
            out["error"] = exc

    helper = threading.Thread(target=second, name="foldpath-unfolding", daemon=True)
    helper.start()
    try:
        run = forward(fwd_ctl)
    except BaseException:
        un_ctl.stop()
        done.set()
        helper.join()
        raise
    finally:
        numba.set_num_threads(cores)  # the kernel may have left this thread's count at one
    with lock:
        out["converged"] = converged(run)
        if out["converged"]:
            un_ctl.stop()
        else:
            un_ctl.set_threads(cores)
        done.set()
    if not out["converged"]:
        ended(run)
        relay.release()
    helper.join()
    if out["converged"]:  # the unfolding is dropped, as if it had never run (nor failed)
        return run, None
    if "error" in out:
        raise out["error"]
    return run, out["unfolded"]

