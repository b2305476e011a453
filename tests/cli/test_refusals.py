"""What a command refuses before it works, and folders it must never replace: each refusal is
one line naming the file or option, exit 2, and the folders already there stay as they were."""

import json

import pytest

from foldpath.cli import main

pytestmark = pytest.mark.integration


def run_cli(args, capsys):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def _one_line(err):
    lines = err.strip().splitlines()
    return len(lines) == 1 and "Traceback" not in err


def _snapshot(folder):
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def folds(tmp_path_factory, data_dir):
    """A fold folder and a batch folder of 1BDD."""
    root = tmp_path_factory.mktemp("folds")
    assert main(["fold", str(data_dir / "1BDD.pdb"), "--out", str(root / "fold"), "--quiet"]) == 0
    assert main(["batch", str(data_dir / "1BDD.pdb"), "--starts", "2", "--out", str(root / "batch"),
                 "--quiet", "--workers", "1"]) == 0
    return root


@pytest.mark.parametrize("option, value, says", [
    ("--max-steps", "0", "--max-steps must be ≥ 1"),
    ("--start-phi-deg", "nan", "start φ must be a finite number"),
    ("--dt", "inf", "dt must be finite and > 0"),
    ("--bead-cap", "inf", "--bead-cap must be finite"),
    ("--walk-step-deg", "-1", "--walk-step-deg must be finite and > 0"),
    ("--seed", "-1", "seed must be ≥ 0"),
    ("--angle-burial", "1000", "the per-angle weights overflow"),
])
def test_options_out_of_range_are_one_line(option, value, says, data_dir, tmp_path, capsys):
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--out", tmp_path / "o", option, value,
                            *(["--rule", "fixed"] if option == "--dt" else [])], capsys)
    assert code == 2 and _one_line(err) and says in err
    assert not (tmp_path / "o").exists() and list(tmp_path.iterdir()) == []


def test_a_fold_does_not_replace_a_batch_nor_a_report_its_input(folds, data_dir, tmp_path, capsys):
    batch, fold = folds / "batch", folds / "fold"
    kept = _snapshot(batch), _snapshot(fold)
    code, out, err = run_cli(["fold", data_dir / "1BDD.pdb", "--out", batch], capsys)
    assert code == 2 and _one_line(err) and "a batch's results" in err
    assert "Formation table" not in out  # refused before folding
    for target in (fold, folds):  # the folder read, and a folder holding it
        code, _, err = run_cli(["report", fold, "--out", target], capsys)
        assert code == 2 and _one_line(err) and "the folder read" in err
    assert (_snapshot(batch), _snapshot(fold)) == kept


def test_out_below_a_file_is_refused_before_the_work(data_dir, tmp_path, capsys):
    (tmp_path / "afile").write_text("keep")
    for command in (["fold", data_dir / "1BDD.pdb"], ["batch", data_dir / "1BDD.pdb", "--starts", "2"],
                    ["compare", data_dir / "1BDD.pdb"]):
        code, out, err = run_cli([*command, "--out", tmp_path / "afile" / "x", "--quiet"], capsys)
        assert code == 2 and _one_line(err) and "is a file" in err, command
    code, _, err = run_cli(["compare", data_dir / "1BDD.pdb", "--out", tmp_path / "afile", "--quiet"], capsys)
    assert code == 2 and _one_line(err) and "is a file" in err
    assert (tmp_path / "afile").read_text() == "keep" and list(tmp_path.iterdir()) == [tmp_path / "afile"]


def test_plot_reads_empty_series_cells_as_missing(folds, tmp_path, capsys):
    """A fallback fold's series.csv leaves the cells of its joined steps empty."""
    import shutil

    fold = tmp_path / "fold"
    shutil.copytree(folds / "fold", fold)
    lines = (fold / "series.csv").read_text().splitlines()
    head = lines[0].split(",")
    cells = lines[5].split(",")
    for col in ("log_beta", "log_phi_hat", "phi_check"):
        cells[head.index(col)] = ""
    lines[5] = ",".join(cells)
    (fold / "series.csv").write_text("\n".join(lines) + "\n")
    code, _, err = run_cli(["plot", fold, "--quiet"], capsys)
    assert code == 0, err
    assert (fold / "time_series.png").stat().st_size > 0


@pytest.mark.parametrize("damage", ["empty", "truncated", "binary", "json"])
def test_a_damaged_batch_folder_is_one_line(damage, folds, tmp_path, capsys):
    import shutil

    batch = tmp_path / "batch"
    shutil.copytree(folds / "batch", batch)
    starts = (batch / "starts.csv").read_text()
    if damage == "empty":
        (batch / "starts.csv").write_text("")
    elif damage == "truncated":
        (batch / "starts.csv").write_text(starts[:40])
    elif damage == "binary":
        (batch / "starts.csv").write_bytes(bytes(range(256)))
    else:
        (batch / "batch.json").write_text("{not json")
    for command in (["stats", batch], ["plot", batch, "--quiet"]):
        code, _, err = run_cli(command, capsys)
        assert code in (0, 2), (command, err)
        if code == 2:
            assert _one_line(err) and str(batch) in err, (command, err)
    json.loads((folds / "batch" / "batch.json").read_text())  # the original is untouched


@pytest.mark.parametrize("args, says", [
    (["chain", "--robots", "4"], "--robots must be ≥ 5"),
    (["independent", "--seed", "-1"], "--seed must be ≥ 0"),
    (["chain", "--values", "-1"], "--values must be finite and ≥ 0"),
    (["independent", "--tightness", "nan"], "--tightness must be finite and > 0"),
])
def test_robots_options_out_of_range_are_one_line(args, says, tmp_path, capsys):
    code, _, err = run_cli(["robots", *args, "--experiment", "noise", "--runs", "2",
                            "--out", tmp_path / "o", "--quiet"], capsys)
    assert code == 2 and _one_line(err) and says in err
    assert not (tmp_path / "o").exists()
