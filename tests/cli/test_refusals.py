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
    """One line of error; the first fold of a cold cache also says it compiles, on stderr."""
    lines = [line for line in err.strip().splitlines()
             if not line.startswith(("foldpath: compiling", "foldpath: kernels ready"))]
    return len(lines) == 1 and lines[0].startswith("foldpath: error: ") and "Traceback" not in err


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
    ("--max-steps", "-5", "--max-steps must be ≥ 1"),  # the bound the field has, not ≥ 0
    ("--unfold-alongside", "-2", "--unfold-alongside must be ≥ -1"),
    ("--radius", "nan", "radius must be finite and ≥ 0"),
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
        assert code == 2 and _one_line(err) and "an input" in err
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
    (["chain", "--robots", "4"], "--robots must lie in 5…10 000"),
    (["independent", "--seed", "-1"], "--seed must be ≥ 0"),
    (["chain", "--values", "-1"], "--values must be numbers in 0…1e6, or inf"),
    (["independent", "--tightness", "nan"], "--tightness must be finite and > 0"),
])
def test_robots_options_out_of_range_are_one_line(args, says, tmp_path, capsys):
    code, _, err = run_cli(["robots", *args, "--experiment", "noise", "--runs", "2",
                            "--out", tmp_path / "o", "--quiet"], capsys)
    assert code == 2 and _one_line(err) and says in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("text, says", [
    ("residue,phi\n10,0.5\n11,abc\n12,0.3\n20,0.1\n", "residue 11: Φ 'abc' is not a number"),
    ("residue,phi\n1000,0.5\n1001,0.2\n1002,0.3\n", "not in the chain, e.g. 1000"),
    ("residue,phi\n10,0.5\n11,0.5\n12,0.5\n20,0.5\n30,0.5\n", "every Φ-value"),
])
def test_a_phi_file_that_cannot_be_compared_says_why(text, says, data_dir, tmp_path, capsys):
    phi = tmp_path / "phi.csv"
    phi.write_text(text)
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--phi", phi, "--out", tmp_path / "o"],
                           capsys)
    assert code == 2 and _one_line(err) and says in err and str(phi) in err
    assert not (tmp_path / "o").exists()


def test_an_experiments_file_with_a_byte_order_mark_reads_and_without_rows_is_refused(data_dir, tmp_path):
    from foldpath.errors import ParameterError
    from foldpath.protein.experiments import read_experiments

    rows = [l for l in (data_dir / "experiments.csv").read_text().splitlines() if not l.startswith("#")]
    plain, marked, header, binary = (tmp_path / n for n in ("a.csv", "b.csv", "c.csv", "d.csv"))
    plain.write_text("\n".join(rows[:4]) + "\n")
    marked.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    header.write_text(rows[0] + "\n")
    binary.write_bytes(bytes(range(256)))
    assert read_experiments(marked) == read_experiments(plain) and len(read_experiments(plain)) == 3
    with pytest.raises(ParameterError, match="header but no units"):
        read_experiments(header)
    with pytest.raises(ParameterError, match="not a text file"):
        read_experiments(binary)


def test_a_truncated_series_is_damage_not_missing_cells(folds, tmp_path, capsys):
    import shutil

    fold = tmp_path / "fold"
    shutil.copytree(folds / "fold", fold)
    lines = (fold / "series.csv").read_text().splitlines()
    (fold / "series.csv").write_text("\n".join(lines[:-1] + [lines[-1][:8]]) + "\n")
    code, _, err = run_cli(["plot", fold, "--quiet"], capsys)
    assert code == 2 and _one_line(err) and "truncated" in err


def test_robots_take_an_unlimited_sensing_range(tmp_path, capsys):
    code, _, err = run_cli(["robots", "independent", "--experiment", "range", "--values", "15,inf",
                            "--runs", "2", "--robots", "10", "--tightness", "100", "--max-steps",
                            "50", "--workers", "1", "--out", tmp_path / "o", "--quiet"], capsys)
    assert code == 0, err
    assert "inf" in (tmp_path / "o" / "summary.csv").read_text()
    ident = json.loads((tmp_path / "o" / "experiment.json").read_text(),
                       parse_constant=lambda c: pytest.fail(f"{c} is not JSON"))
    assert ident["values"][-1] == "inf"  # strict JSON, which other tools read
    code, _, err = run_cli(["robots", "independent", "--experiment", "range", "--values", "15,inf",
                            "--runs", "2", "--robots", "10", "--tightness", "100", "--max-steps",
                            "50", "--workers", "1", "--out", tmp_path / "o", "--quiet"], capsys)
    assert code == 0, err  # the same experiment again: its identity reads back equal


@pytest.mark.parametrize("command", [
    ["batch", "1BDD", "--starts", "2"],
    ["robots", "independent", "--experiment", "range", "--values", "15", "--runs", "1",
     "--robots", "10", "--tightness", "100", "--max-steps", "5", "--workers", "1"],
])
def test_a_malformed_dask_address_leaves_nothing_behind(tmp_path, capsys, data_dir, command):
    pytest.importorskip("dask.distributed")
    if command[0] == "batch":
        command = ["batch", data_dir / "1BDD.pdb", *command[2:]]
    out = tmp_path / "new" / "o"
    code, _, err = run_cli([*command, "--scheduler", "not-an-address", "--out", out, "--quiet"],
                           capsys)
    assert code == 2 and _one_line(err) and "not-an-address" in err, err
    assert not (tmp_path / "new").exists()  # neither the folder nor the parent it made


def test_no_command_is_a_usage_error_with_the_commands_listed(capsys):
    code, out, err = run_cli([], capsys)
    assert code == 2 and out == ""
    assert "usage: foldpath" in err and "fold" in err and "batch" in err


def test_compare_says_which_units_it_cannot_score(data_dir, tmp_path, capsys):
    """A unit beyond the folded chain, one without a native contact and a structure no row names
    are each a note on stderr; the units that can be timed are scored as before."""
    exp = tmp_path / "exp.csv"
    exp.write_text("pdb,chain,unit,residues,stage,evidence,source\n"
                   "1BDD,,a1,10-19,early,,\n"
                   "1BDD,,a3,42-55,late,,\n"
                   "1BDD,,far,300-310,late,,\n"
                   "1BDD,,tail,1-2,late,,\n")
    code, out, err = run_cli(["compare", data_dir / "1BDD.pdb", data_dir / "1GB1.pdb",
                              "--experiments", exp, "--out", tmp_path / "c", "--max-steps", "300"],
                             capsys)
    assert code == 0, err
    assert "unit far (300-310): its residues are not in the folded chain" in err
    assert "unit tail holds no native contact" in err
    assert "1GB1 chain A: no row of the experiments file names this chain" in err
    assert "unit a1" not in err and "unit a3" not in err
    import pandas as pd

    row = pd.read_csv(tmp_path / "c" / "compare.csv").set_index("pdb").loc["1BDD"]
    assert row.exp_pairs == 1  # a1 before a3: the one pair both scored units make


def test_the_traceback_variable_raises_the_error_with_its_causes(folds, tmp_path, capsys,
                                                                  monkeypatch):
    """FOLDPATH_TRACEBACK=1: the error a bug report needs, with the parser's error as its cause,
    instead of the one line."""
    import shutil

    from foldpath.errors import ParameterError

    fold = tmp_path / "fold"
    shutil.copytree(folds / "fold", fold)
    (fold / "summary.json").write_text("{not json")
    code, _, err = run_cli(["plot", fold, "--quiet"], capsys)
    assert code == 2 and _one_line(err)
    monkeypatch.setenv("FOLDPATH_TRACEBACK", "1")
    with pytest.raises(ParameterError) as info:
        main(["plot", str(fold), "--quiet"])
    assert isinstance(info.value.__cause__, ValueError)  # json's own error, kept as the cause


@pytest.mark.parametrize("args, says", [
    (["fold", "1BDD", "--frames", "1.5"], "argument --frames"),
    (["fold"], "required: PDB_OR_ID"),
    (["bogus"], "invalid choice: 'bogus'"),
])
def test_an_option_argparse_refuses_is_one_line_pointing_at_the_help(capsys, args, says):
    with pytest.raises(SystemExit) as info:
        main(args)
    err = capsys.readouterr().err
    assert info.value.code == 2 and len(err.strip().splitlines()) == 1
    assert says in err and "--help)" in err and "usage:" not in err


def test_a_whole_number_too_large_for_the_kernels_is_refused_before_the_fold(data_dir, tmp_path,
                                                                             capsys):
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--frames", str(10**20), "--out",
                            tmp_path / "o"], capsys)
    assert code == 2 and _one_line(err) and "--frames" in err and "too large" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("text", ["[1, 2]", "\"text\"", "\xff\xfe"])
def test_a_batch_json_that_is_not_a_record_is_damage(data_dir, tmp_path, capsys, text):
    out = tmp_path / "b"
    out.mkdir()
    (out / "batch.json").write_bytes(text.encode("latin-1"))
    code, _, err = run_cli(["batch", data_dir / "1BDD.pdb", "--starts", "2", "--workers", "1",
                            "--max-steps", "50", "--out", out, "--quiet"], capsys)
    assert code == 2 and _one_line(err) and "batch.json is damaged" in err
    assert sorted(p.name for p in out.iterdir()) == ["batch.json"]


def test_a_fold_never_replaces_a_folder_holding_its_own_input(folds, tmp_path, capsys, data_dir):
    """A fold folder of ours that now also holds the PDB file (or the Φ file) being read: the
    fold would have replaced it whole, input included."""
    import shutil

    target = tmp_path / "fold"
    shutil.copytree(folds / "fold", target)
    shutil.copy(data_dir / "1BDD.pdb", target / "1BDD.pdb")
    shutil.copy(data_dir / "phi" / "1GB1.csv", target / "phi.csv")
    before = _snapshot(target)
    for extra in ([], ["--phi", target / "phi.csv"]):
        pdb = target / "1BDD.pdb" if not extra else data_dir / "1BDD.pdb"
        code, _, err = run_cli(["fold", pdb, *extra, "--out", target, "--max-steps", "5"],
                               capsys)
        assert code == 2 and _one_line(err) and "an input" in err, err
        assert _snapshot(target) == before


@pytest.mark.parametrize("rows, says", [
    (["10,0.5", "11,inf", "12,0.2"], "residue 11: Φ inf is not finite"),
    (["10,0.5", "11,0.4", "10,0.2", "13,0.1"], "residue 10 has two rows"),
])
def test_a_phi_file_with_an_infinite_value_or_a_residue_twice_is_refused(data_dir, tmp_path,
                                                                         capsys, rows, says):
    phi = tmp_path / "phi.csv"
    phi.write_text("residue,phi\n" + "\n".join(rows) + "\n")
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--phi", phi, "--out", tmp_path / "o"],
                           capsys)
    assert code == 2 and _one_line(err) and says in err and str(phi) in err
    assert not (tmp_path / "o").exists()


def test_an_undefined_phi_correlation_is_null_in_valid_json(data_dir, tmp_path, capsys):
    """A path that never reaches Q = 0.5 has a constant profile: its correlations are undefined,
    written as null (NaN is not JSON) and printed as such, with no warning on stderr."""
    code, out, err = run_cli(["fold", data_dir / "1GB1.pdb", "--max-steps", "20", "--phi",
                              data_dir / "phi" / "1GB1.csv", "--out", tmp_path / "o"], capsys)
    assert code == 0, err
    got = json.loads((tmp_path / "o" / "phi_correlation.json").read_text(),
                     parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert got["spearman"] is None and got["pearson"] is None
    assert isinstance(got["contact_count_spearman"], float)
    assert isinstance(got["segments_spearman"], float)  # the baselines need no pathway
    assert "Spearman undefined" in out and "Warning" not in err
    assert f"two-segment model {got['segments_spearman']:+.2f}" in out


@pytest.mark.parametrize("command", [["batch", "1BDD", "--starts", "2"], ["compare", "1BDD"]])
@pytest.mark.parametrize("workers", ["0", "-1"])
def test_no_worker_is_a_refusal(tmp_path, capsys, command, workers):
    code, _, err = run_cli([*command, "--workers", workers, "--out", tmp_path / "o"], capsys)
    assert code == 2 and _one_line(err) and "--workers must be ≥ 1" in err
    assert not (tmp_path / "o").exists()


def test_a_batch_list_is_read_whole_before_any_batch(data_dir, tmp_path, capsys):
    """A bad second entry is found before the first entry's batch runs (nothing is written);
    a byte-order mark is not part of the first name."""
    lst = tmp_path / "list.txt"
    lst.write_bytes(b"\xef\xbb\xbf" + f"{data_dir / '1BDD.pdb'}\n{tmp_path / 'none.pdb'}\n".encode())
    code, _, err = run_cli(["batch", "--list", lst, "--starts", "2", "--workers", "1",
                            "--out", tmp_path / "o"], capsys)
    assert code == 2 and _one_line(err) and "none.pdb" in err and "1BDD" not in err
    assert not (tmp_path / "o").exists()
    binary = tmp_path / "binary.txt"
    binary.write_bytes(b"ab\x01\x02cd\n")
    code, _, err = run_cli(["compare", "--list", binary, "--out", tmp_path / "c"], capsys)
    assert code == 2 and _one_line(err) and "control characters" in err and str(binary) in err


def test_compare_that_compares_nothing_writes_nothing_and_never_into_other_results(
        folds, tmp_path, capsys):
    code, _, err = run_cli(["compare", tmp_path / "none.pdb", "--out", tmp_path / "c"], capsys)
    assert code == 2 and "none.pdb" in err and not (tmp_path / "c").exists()
    before = _snapshot(folds / "fold")
    code, _, err = run_cli(["compare", "1BDD", "--out", folds / "fold"], capsys)
    assert code == 2 and _one_line(err) and "a fold's results" in err
    assert _snapshot(folds / "fold") == before


@pytest.mark.parametrize("option", ["--min-separation", "--beta-separation"])
def test_a_separation_beyond_the_chain_is_refused_before_the_fold(data_dir, tmp_path, capsys,
                                                                  option):
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", option, "1000000", "--out",
                            tmp_path / "o"], capsys)  # 1BDD: 60 residues
    assert code == 2 and _one_line(err) and option in err and "at most 59" in err
    assert not (tmp_path / "o").exists()


def test_running_out_of_memory_is_one_line_and_exit_1(data_dir, tmp_path, capsys, monkeypatch):
    def no_memory(*a, **k):
        raise MemoryError

    import importlib

    module = importlib.import_module("foldpath.protein.fold")  # the package's name is the function
    monkeypatch.setattr(module, "fold", no_memory)
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--out", tmp_path / "o"], capsys)
    assert code == 1 and _one_line(err) and "not enough memory for this fold" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("option, value", [("--runs", "10000000000"), ("--robots", "100000000"),
                                           ("--values", "1e308"), ("--max-steps", "1000000000")])
def test_robot_sizes_beyond_any_experiment_are_refused(tmp_path, capsys, option, value):
    code, _, err = run_cli(["robots", "independent", option, value, "--out", tmp_path / "o"],
                           capsys)
    assert code == 2 and _one_line(err) and option in err
    assert not (tmp_path / "o").exists()


def test_an_output_folder_that_cannot_be_written_is_refused_before_the_fold(data_dir, tmp_path,
                                                                            capsys, monkeypatch):
    """Tried, not read off permission bits (which say nothing to root, nor of a read-only
    mount): here the trial folder cannot be made."""
    import tempfile

    real = tempfile.mkdtemp

    def refused(*a, **k):
        if k.get("prefix") == ".foldpath-probe-":
            raise PermissionError(13, "Permission denied")
        return real(*a, **k)

    monkeypatch.setattr(tempfile, "mkdtemp", refused)
    called = []
    import importlib

    module = importlib.import_module("foldpath.protein.fold")  # the package's name is the function
    monkeypatch.setattr(module, "fold", lambda *a, **k: called.append(1))
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--out", tmp_path / "o"], capsys)
    assert code == 2 and _one_line(err) and "cannot write in" in err and not called


def test_a_phi_file_numbered_off_the_chain_is_refused_before_the_fold(data_dir, tmp_path, capsys):
    phi = tmp_path / "phi.csv"
    phi.write_text("residue,phi\n510,0.5\n511,0.4\n12,0.2\n")
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--phi", phi, "--out", tmp_path / "o",
                            "--max-steps", "100000"], capsys)
    assert code == 2 and _one_line(err) and "only 1 of its residues with a Φ-value are in the chain" in err
    assert "2 of the file's residues are not in the chain, e.g. 510" in err
    assert not (tmp_path / "o").exists()


def test_plot_of_a_damaged_fold_replaces_no_figure(folds, tmp_path, capsys):
    """The figures are drawn aside and moved in only when all are drawn: a zero-byte
    trajectory.pdb leaves the folder as it was."""
    import shutil

    fold = tmp_path / "fold"
    shutil.copytree(folds / "fold", fold)
    (fold / "trajectory.pdb").write_text("")
    before = _snapshot(fold)
    code, _, err = run_cli(["plot", fold, "--quiet"], capsys)
    assert code == 2 and _one_line(err)
    assert _snapshot(fold) == before and not list(fold.glob(".plot-*"))


def test_a_report_never_writes_into_the_batch_it_reads(folds, tmp_path, capsys):
    """Its figures are drawn in the report's folder: a figure the batch folder already holds
    (from `foldpath plot`) stays, and nothing is added."""
    import shutil

    batch = tmp_path / "batch"
    shutil.copytree(folds / "batch", batch)
    (batch / "sequence_bars.png").write_bytes(b"the user's own figure")
    before = _snapshot(batch)
    code, _, err = run_cli(["report", batch, "--out", tmp_path / "r"], capsys)
    assert code == 0, err
    assert _snapshot(batch) == before
    assert (tmp_path / "r" / "report.html").exists()


def test_empty_regions_and_model_zero_are_refused(data_dir, tmp_path, capsys):
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--regions", "", "--out",
                            tmp_path / "o"], capsys)
    assert code == 2 and _one_line(err) and "--regions is empty" in err  # not the file's records
    with pytest.raises(SystemExit) as info:
        main(["fold", str(data_dir / "1BDD.pdb"), "--model", "0"])
    assert info.value.code == 2 and "numbered from 1" in capsys.readouterr().err


def test_a_report_of_a_running_batch_leaves_the_batch_as_it_is(folds, tmp_path, capsys):
    """Its statistics so far are worked out in the report's folder (the batch writes its own
    when it ends)."""
    import shutil

    batch = tmp_path / "batch"
    shutil.copytree(folds / "batch", batch)
    for name in ("summary.json", "sequences.csv", "formation_table.csv"):
        (batch / name).unlink()
    before = _snapshot(batch)
    code, _, err = run_cli(["report", batch, "--out", tmp_path / "r"], capsys)
    assert code == 0, err
    assert _snapshot(batch) == before
    assert "Sequences (Tables 4.3, 4.4)" in (tmp_path / "r" / "report.md").read_text()
    assert not list((tmp_path / "r").rglob("starts.csv"))  # no copy of the batch left there


def test_a_folder_given_twice_is_reported_once(folds, tmp_path, capsys):
    (tmp_path / "link").symlink_to(folds / "fold")  # another name of the same folder
    code, _, err = run_cli(["report", folds / "fold", tmp_path / "link", "--out",
                            tmp_path / "r"], capsys)
    assert code == 0, err
    assert "given twice; reported once" in err
    assert (tmp_path / "r" / "report.md").read_text().count("## Fold") == 1


def test_phi_rows_with_blank_cells_or_spaces_read_as_before(data_dir, tmp_path, capsys):
    """A spreadsheet's export: blank rows, a residue with a space after it; and a residue
    without a Φ-value does not count towards the three the correlation needs."""
    phi = tmp_path / "phi.csv"
    phi.write_text("residue,phi\n10 ,0.5\n20,0.1\n30,0.9\n40,\n,\n,\n")
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--phi", phi, "--out", tmp_path / "o",
                            "--quiet"], capsys)
    assert code == 0, err
    assert json.loads((tmp_path / "o" / "phi_correlation.json").read_text())["n"] == 3
    phi.write_text("residue,phi\n10,0.5\n20,0.1\n30,\n")
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--phi", phi, "--out", tmp_path / "p"],
                           capsys)
    assert code == 2 and "only 2 of its residues with a Φ-value" in err
    assert not (tmp_path / "p").exists()


def test_a_batch_resumed_with_fewer_starts_is_refused_before_its_folds(folds, tmp_path, capsys,
                                                                       monkeypatch):
    import importlib
    import shutil

    batch = tmp_path / "batch"
    shutil.copytree(folds / "batch", batch)  # 2 starts
    module = importlib.import_module("foldpath.protein.batch")
    monkeypatch.setattr(module, "fold", lambda *a, **k: pytest.fail("folded before refusing"))
    code, _, err = run_cli(["batch", "1BDD", "--starts", "1", "--workers", "1", "--out", batch,
                            "--quiet"], capsys)
    assert code == 2 and _one_line(err) and "beyond the 1 asked for now" in err


def test_robot_options_that_would_be_ignored_are_refused(tmp_path, capsys):
    """--values "," is no list (it ran the defaults); the figures set takes none of a sweep's
    own options (it ignored them)."""
    with pytest.raises(SystemExit) as info:
        main(["robots", "independent", "--values", ",", "--out", str(tmp_path / "o")])
    assert info.value.code == 2 and "holds no number" in capsys.readouterr().err
    code, _, err = run_cli(["robots", "figures", "--robots", "10", "--values", "1,2",
                            "--out", tmp_path / "f"], capsys)
    assert code == 2 and _one_line(err) and "--robots, --values do not apply" in err
    assert not (tmp_path / "f").exists() and not (tmp_path / "o").exists()


def test_a_report_names_only_the_damaged_folder(folds, tmp_path, capsys):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(folds / "fold", bad)
    (bad / "contacts.csv").write_text("not,a\ncontacts,file\n")
    code, _, err = run_cli(["report", folds / "fold", bad, "--out", tmp_path / "r"], capsys)
    assert code == 2 and _one_line(err) and str(bad) in err
    assert str(folds / "fold") + "," not in err and not err.count(str(folds / "fold"))


def test_compare_refuses_a_missing_file_before_any_fold(data_dir, tmp_path, capsys):
    code, _, err = run_cli(["compare", data_dir / "1BDD.pdb", tmp_path / "none.pdb", "--out",
                            tmp_path / "c", "--max-steps", "5"], capsys)
    assert code == 2 and _one_line(err) and "none.pdb: file not found" in err
    assert not (tmp_path / "c").exists()


def test_a_torn_last_row_of_starts_csv_is_damage_only_in_a_finished_batch(folds, tmp_path,
                                                                          capsys):
    """Each start is appended as one whole row. A last line without its end in a finished batch
    (summary.json written) is damage; in a batch still running or killed it is the row being
    written, left out as a resume leaves it out."""
    import shutil

    batch = tmp_path / "batch"
    shutil.copytree(folds / "batch", batch)
    text = (batch / "starts.csv").read_text()
    lines = text.splitlines(keepends=True)
    (batch / "starts.csv").write_text("".join(lines[:2]) + ",".join(lines[2].split(",")[:5]) + ",")
    code, _, err = run_cli(["stats", batch], capsys)
    assert code == 2 and _one_line(err) and "starts.csv ends inside a row" in err, err
    (batch / "summary.json").unlink()  # as a killed batch leaves it
    code, out, err = run_cli(["stats", batch], capsys)
    assert code == 0 and "(1 converged start" in out, (out, err)
    (batch / "starts.csv").write_text(lines[0] + ",".join(lines[1].split(",")[:5]) + "\n" + lines[2])
    code, _, err = run_cli(["stats", batch], capsys)  # a whole line without its status
    assert code == 2 and _one_line(err) and "row 1 of 2 is incomplete" in err, err


def test_a_fold_with_a_non_letter_insertion_code_writes_its_files(data_dir, tmp_path, capsys):
    """A damaged file's insertion code ('*', as '?' in a real 1TIT) is kept in the residue's ID
    and written back in native.pdb's insertion-code column."""
    lines = (data_dir / "1BDD.pdb").read_text().splitlines(keepends=True)
    f = tmp_path / "star.pdb"
    f.write_text("".join(l[:26] + "*" + l[27:] if l.startswith("ATOM") and int(l[22:26]) == 30
                         else l for l in lines))
    code, _, err = run_cli(["fold", f, "--out", tmp_path / "o", "--quiet"], capsys)
    assert code == 0, err
    ca = [l for l in (tmp_path / "o" / "native.pdb").read_text().splitlines()
          if l.startswith("ATOM") and l[22:26].strip() == "30"]
    assert len(ca) == 1 and ca[0][26] == "*"


def test_an_empty_out_a_dangling_link_and_a_folder_as_experiments_are_one_line(data_dir, tmp_path,
                                                                               capsys):
    """`--out ""` (an unset variable in a script) is refused, not taken as the default folder; a
    link to nothing says so; a folder given as the experiments file says it is a folder."""
    code, _, err = run_cli(["fold", data_dir / "1BDD.pdb", "--out", ""], capsys)
    assert code == 2 and _one_line(err) and "--out is empty" in err
    link = tmp_path / "gone.pdb"
    link.symlink_to(tmp_path / "nothing.pdb")
    code, _, err = run_cli(["fold", link, "--out", tmp_path / "o"], capsys)
    assert code == 2 and _one_line(err) and "a link to nothing" in err and str(link) in err
    code, _, err = run_cli(["compare", data_dir / "1BDD.pdb", "--experiments", tmp_path,
                            "--out", tmp_path / "c"], capsys)
    assert code == 2 and _one_line(err) and "is a directory, not an experiments file" in err
    assert not (tmp_path / "o").exists() and not (tmp_path / "c").exists()
