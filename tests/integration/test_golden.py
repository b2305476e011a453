"""Outputs held byte-identical across refactors (issue: kernels by concept).

tests/golden.json holds the sha256 of every result file a refactor must not change: for 1BDD,
1GB1, 2PTL and a 250-bead synthetic bundle (the long chains' pair loop) the fold folder's
summary.json (timings, versions and parameters removed; the parameters are held by name, so a
parameter added later with its default changes nothing), formation_table.csv, contacts.csv,
series.csv, profile.csv and trajectory.pdb; starts.csv of a 48-start 1BDD batch; runs.csv of a
robot-chain and of a free-robot sweep, with the environment they were recorded in (numba,
numpy, Python, the C library and the CPU as LLVM names it: libm's and OpenBLAS's code, and so
the last bits, differ between CPUs, and a path with escapes follows them), one record per
environment; an environment without a record skips the test. Record anew (only when a change of
results is intended, and say so in the commit, or in a new environment before a refactor) with
FOLDPATH_RECORD_GOLDEN=1, which replaces this environment's record and keeps the others.
"""

import hashlib
import json
import os
from pathlib import Path

import pytest

from foldpath.cli import main
from foldpath.protein.energetics import THESIS
from foldpath.protein.output import write_chain_pdb
from foldpath.protein.synthetic import helix_bundle

pytestmark = pytest.mark.integration

GOLDEN = Path(__file__).resolve().parents[1] / "golden.json"
LONG_CHAIN = "bundle250/"
FOLD_FILES = ("formation_table.csv", "contacts.csv", "series.csv", "profile.csv", "trajectory.pdb")
VOLATILE = ("run_seconds", "wall_seconds", "compile_seconds", "versions", "timings",
            "source")  # source: the input path, which differs between checkouts


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _summary_sha(path: Path) -> str:
    """The summary without its volatile fields and without its parameters (held by name)."""
    s = json.loads(path.read_text())
    for k in VOLATILE + ("parameters",):
        s.pop(k, None)
    return _sha(json.dumps(s, sort_keys=True).encode())


def _parameters(path: Path) -> dict:
    return json.loads(path.read_text())["parameters"]


# the thesis's attraction (γ alone), whatever the default: these outputs are the thesis model's
THESIS_ATTRACTION = [f"--{k.replace('_', '-')}={v}" for k, v in THESIS.items()]


def _fold_outputs(out: dict, params: dict, name: str, pdb: Path, tmp: Path) -> None:
    """Fold ``pdb`` under the thesis's attraction; the hashes of its folder's files into ``out``
    and its parameters into ``params``, under ``name``."""
    d = tmp / name
    assert main(["fold", str(pdb), "--out", str(d), "--quiet", *THESIS_ATTRACTION]) == 0
    out[f"{name}/summary.json"] = _summary_sha(d / "summary.json")
    params[name] = _parameters(d / "summary.json")
    for f in FOLD_FILES:
        out[f"{name}/{f}"] = _sha((d / f).read_bytes())


def _outputs(tmp: Path, data_dir: Path, params: dict) -> dict:
    out = {}
    for pdb in ("1BDD", "1GB1", "2PTL"):
        _fold_outputs(out, params, pdb, data_dir / f"{pdb}.pdb", tmp)
    # a chain of PARALLEL_FROM beads or more: the blocked pair loop by diagonals, over threads
    long = tmp / "bundle250.pdb"
    write_chain_pdb(helix_bundle(250), long)
    _fold_outputs(out, params, "bundle250", long, tmp)
    b = tmp / "batch"
    assert main(["batch", str(data_dir / "1BDD.pdb"), "--starts", "48", "--out", str(b), "--quiet",
                 *THESIS_ATTRACTION]) == 0
    out["1BDD-batch/starts.csv"] = _sha((b / "starts.csv").read_bytes())
    for scenario, extra in (("chain", ["--experiment", "tightness", "--runs", "3"]),
                            ("independent", ["--experiment", "noise", "--runs", "3"])):
        r = tmp / scenario
        assert main(["robots", scenario, *extra, "--out", str(r), "--quiet"]) == 0
        out[f"robots-{scenario}/runs.csv"] = _sha((r / "runs.csv").read_bytes())
    return out


def _env() -> dict:
    """What the bytes depend on besides foldpath: floating point is the same only with the same
    numerical libraries and Python."""
    import platform

    import llvmlite.binding as ll
    import numba
    import numpy as np

    return {"numba": numba.__version__, "numpy": np.__version__,
            "python": platform.python_version(), "machine": platform.machine(),
            "libc": " ".join(platform.libc_ver()), "cpu": ll.get_host_cpu_name()}


def test_outputs_are_byte_identical_to_the_recorded_ones(tmp_path, data_dir):
    params = {}
    records = json.loads(GOLDEN.read_text())["records"]
    if os.environ.get("FOLDPATH_RECORD_GOLDEN"):
        got = _outputs(tmp_path, data_dir, params)
        records = [r for r in records if r["environment"] != _env()]
        records.append({"environment": _env(), "sha256": got, "parameters": params})
        GOLDEN.write_text(json.dumps({"records": records}, indent=1, sort_keys=True) + "\n")
        pytest.skip("recorded this environment's outputs in tests/golden.json")
    recorded = next((r for r in records if r["environment"] == _env()), None)
    if recorded is None:
        pytest.skip(f"no golden outputs recorded for {_env()} (recorded: "
                    f"{[r['environment'] for r in records]}): record them "
                    "(FOLDPATH_RECORD_GOLDEN=1) before a refactor")
    got = _outputs(tmp_path, data_dir, params)
    want = recorded["sha256"]
    assert set(want) <= set(got)
    # a record may lack the long chain's files (LONG_CHAIN): the row kernel of the blocked pair
    # loop (2026-12-25) changed their last bits, and an environment recorded before it keeps the
    # thesis model's files only until it is recorded anew; every other file must be held
    assert all(k.startswith(LONG_CHAIN) for k in set(got) - set(want))
    changed = [k for k in want if got[k] != want[k]]
    assert not changed, f"outputs changed: {changed}"
    # parameters by name: a parameter added since (with a default) changes no recorded run
    for pdb, rec in recorded["parameters"].items():
        differ = {k: (v, params[pdb].get(k)) for k, v in rec.items() if params[pdb].get(k) != v}
        assert not differ, f"{pdb}: parameters changed (recorded, now): {differ}"
