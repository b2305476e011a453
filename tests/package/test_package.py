"""foldpath as an installed library: a wheel in a fresh venv, run from outside the checkout, and
the README's Python example."""

import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def wheel_env(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    cmd = [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w", str(tmp / "dist")]
    if subprocess.run(cmd + ["--no-build-isolation"], capture_output=True).returncode != 0:
        subprocess.run(cmd, check=True, capture_output=True)
    (wheel,) = (tmp / "dist").glob("foldpath-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([py, "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True)
    # the dependencies (numpy, numba, …) come from this environment's site-packages; a plain path
    # entry, so this environment's own (editable) foldpath is not visible there
    site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    Path(site, "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    work = tmp / "elsewhere"
    work.mkdir()
    shutil.copy(ROOT / "data" / "1BDD.pdb", work / "1BDD.pdb")
    env = {k: v for k, v in os.environ.items() if not k.startswith("FOLDPATH")}
    env["FOLDPATH_OFFLINE"] = "1"
    env["FOLDPATH_CACHE"] = str(tmp / "cache")
    return venv, work, env


def _run(venv, work, env, *args):
    return subprocess.run([str(a) for a in args], cwd=work, env=env, capture_output=True, text=True,
                          timeout=600)


@pytest.mark.integration
@pytest.mark.slow
def test_wheel_works_outside_the_checkout(wheel_env):
    venv, work, env = wheel_env
    fp = venv / "bin" / "foldpath"
    r = _run(venv, work, env, fp, "fold", "1BDD.pdb", "--preset", "thesis", "--out", "a")
    assert r.returncode == 0, r.stderr
    assert "Sequence: α3, α1, α2, α2-α3, α1-α3" in r.stdout  # Table 4.1, the thesis's rule
    r = _run(venv, work, env, fp, "fold", "1GB1", "--out", "b", "--quiet")  # the shipped copy
    assert r.returncode == 0, r.stderr
    assert json.loads((work / "b" / "summary.json").read_text())["status"] == "converged"
    r = _run(venv, work, env, fp, "compare", "1BDD", "1GB1", "--out", "c")
    assert r.returncode == 0, r.stderr
    assert "| 1BDD |" in r.stdout and "| 1GB1 |" in r.stdout  # a row for each
    snippet = ("import foldpath, pathlib; p = foldpath.fold('1BDD'); print(p.status, p.sequence);"
               "print(pathlib.Path(foldpath.__file__).resolve())")
    r = _run(venv, work, env, venv / "bin" / "python", "-c", snippet)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("converged") and str(venv) in r.stdout  # the wheel, not the checkout


@pytest.mark.integration
def test_readme_python_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "the README has a Python example"
    monkeypatch.chdir(tmp_path)
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})


@pytest.mark.integration
def test_api_and_cli_write_the_same_summary(tmp_path, data_dir):
    """One policy: foldpath.fold(path) and `foldpath fold path` give the same summary.json."""
    import foldpath
    from foldpath.cli import main
    from foldpath.protein.synthetic import main as synth

    pdb300 = tmp_path / "syn300.pdb"
    assert synth(["300", "--out", str(pdb300)]) == 0
    for path, extra in ((data_dir / "1BDD.pdb", []), (pdb300, ["--max-steps", "300"])):
        kw = {"max_steps": 300} if extra else {}
        foldpath.fold(str(path), **kw).save(tmp_path / "api")
        assert main(["fold", str(path), "--out", str(tmp_path / "cli"), "--quiet", *extra]) == 0
        a, b = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("api", "cli"))
        for s in (a, b):
            s.pop("run_seconds")
        assert a == b
        shutil.rmtree(tmp_path / "api")
        shutil.rmtree(tmp_path / "cli")


def test_read_of_save_equals_the_result(tmp_path, chains, monkeypatch):
    import numpy as np
    import pandas as pd

    import foldpath

    p = foldpath.fold(chains("1GB1"))
    with monkeypatch.context() as m:  # a fold's tables are built in memory, not parsed from text
        m.setattr(pd, "read_csv", lambda *a, **k: pytest.fail("a Pathway in memory read a CSV"))
        mem = {n: getattr(p, n)() for n in ("formation_table", "contacts", "series", "profile")}
    q = foldpath.read(p.save(tmp_path / "g"))
    assert q.summary == p.summary and q.sequence == p.sequence and q.status == p.status
    pd.testing.assert_frame_equal(q.table, p.table)
    for name, frame in mem.items():  # the same columns, types and values (to the file's digits)
        pd.testing.assert_frame_equal(getattr(q, name)(), frame)
    assert p.series()["escape"].dtype == object and isinstance(p.contacts()["res_i"].iloc[0], str)
    np.testing.assert_allclose(q.trajectory, p.trajectory, atol=5e-4 + 1e-9)  # PDB's 3 decimals
    np.testing.assert_array_equal(q.frame_steps, p.frame_steps)
    assert p.table.loc["b3", "b4"] < p.table.loc["b1", "b2"]  # β3-β4 forms before β1-β2
    b = foldpath.batch(chains("1BDD"), starts=3, workers=1, out=tmp_path / "b")
    r = foldpath.read(tmp_path / "b")
    pd.testing.assert_frame_equal(r.starts, b.starts)
    assert r.sequences["count"].sum() == (b.starts["status"] == "converged").sum()


@pytest.mark.integration
def test_figures_leave_the_backend_alone():
    code = ("import matplotlib; matplotlib.use('svg'); import foldpath;"
            "p = foldpath.fold('1BDD', max_steps=20); f = p.plot('time_series');"
            "import matplotlib.figure as m; assert isinstance(f, m.Figure);"
            "assert matplotlib.get_backend().lower() == 'svg', matplotlib.get_backend()")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr


def test_no_reference_outside_the_repository():
    pattern = re.compile(r"\.\./shared|SPEC\.md|SPEC §")
    hits = []
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True).stdout.split()
    for path in (ROOT / f for f in tracked + ["README.md"]):
        if not path.is_file() or path.is_symlink():
            continue
        if path.suffix in (".py", ".md", ".json", ".toml", ".ipynb", ".csv", "") and path.stat().st_size < 2e6:
            try:
                text = path.read_text()
            except UnicodeDecodeError:
                continue
            if pattern.search(text) and path.name != "test_package.py":
                hits.append(str(path.relative_to(ROOT)))
    assert not hits, hits


def test_every_top_level_name_stays_the_api_after_the_submodules_are_imported():
    """`foldpath.compare(...)` after `from foldpath.comparison import …` (a notebook does both)
    or after the CLI ran: no submodule may share a name with the API, or importing it replaces
    the function on the package."""
    import importlib
    import pkgutil

    import foldpath
    from foldpath import api

    for info in pkgutil.iter_modules(foldpath.__path__):
        importlib.import_module(f"foldpath.{info.name}")
    for name in foldpath._API:
        assert getattr(foldpath, name) is getattr(api, name), name
