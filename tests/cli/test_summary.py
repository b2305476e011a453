"""What `foldpath fold` and `foldpath compare` print: the short summary of a fold with many
elements, --full, the time units, the progress line, compare's columns."""

import io
import re

import pytest

from foldpath.cli import main
from foldpath.protein.energetics import THESIS
from foldpath.protein import output

# `foldpath fold data/1BDD.pdb` as main printed it before the short summary (the run time cut)
BDD = """\
1BDD chain A, residues 1-60 (p = 60, 115 DOF), elements from file records, contacts |i-j| >= 3 under 7 Å: 93

Formation table (mean first-formation step of native contacts):
Names (Regions)  α1 (10-19)  α2 (25-37)  α3 (42-55)
α1 (10-19)            175.2         N/A       218.5
α2 (25-37)              N/A       176.2       213.5
α3 (42-55)            218.5       213.5       175.9

Sequence: α1, α3, α2, α2-α3, α1-α3
1BDD chain A: 219 steps, converged, final RMSD 0.22 Å, γ 0.433 deg², run TIME
Wrote OUT/
"""


def _fake_summary(n_el=39, n_events=150):
    names = [f"a{i + 1}" if i % 2 == 0 else f"b{i + 1}" for i in range(n_el)]
    table = {}
    for a in range(n_el):
        for b in range(a, n_el):
            key = names[a] if a == b else f"{names[a]}-{names[b]}"
            table[key] = float(a + b) if (b - a) % 3 == 0 else None
    pretty = [f"α{i}-β{i + 1}" for i in range(n_events)]
    return dict(elements={n: ["1", "2"] for n in names}, table=table, sequence_pretty=pretty,
                contacts_formed=1200, n_contacts=1234)


def test_short_summary_of_39_elements_fits_a_terminal():
    s = _fake_summary()
    out = "foldpath-out/" + "X" * 40
    lines = output.short_summary(s, out)
    assert 3 <= len(lines) <= 8 and max(len(x) for x in lines) <= 160
    text = "\n".join(lines)
    assert "39 elements (20 helices, 19 strands)" in text
    assert "1200 of 1234 native contacts" in text
    assert "α0-β1, α1-β2" in text and "α149-β150" in text  # the first and the last events
    assert "α70-β71" not in text  # the middle is cut
    assert f"{out}/formation_table.csv" in text and f"{out}/summary.json" in text
    assert "150 events" in text
    # a very long path is cut at the width too
    assert max(len(x) for x in output.short_summary(s, "d" * 300)) <= 160


def test_short_summary_keeps_a_short_sequence_whole():
    lines = output.short_summary(_fake_summary(14, 9), "o")
    assert any(x.startswith("Sequence: α0-β1") and x.endswith("α8-β9") for x in lines)


@pytest.mark.parametrize("seconds, text", [(0.0097, "9.7 ms"), (0.9994, "999.4 ms"),
                                           (1.0, "1.0 s"), (124.3029, "124.3 s")])
def test_time_units(seconds, text):
    assert output.format_seconds(seconds) == text


def _fold(args, capsys):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out, err


# the thesis's attraction: the layout under test, on the path these lines were recorded from
THESIS_ATTRACTION = [f"--{k.replace('_', '-')}={v}" for k, v in THESIS.items()]


@pytest.mark.integration
def test_fold_1bdd_prints_what_it_printed_before(data_dir, tmp_path, capsys):
    o = tmp_path / "o"
    out, err = _fold(["fold", data_dir / "1BDD.pdb", "--out", o, *THESIS_ATTRACTION], capsys)
    got = re.sub(r"run \d+\.\d (ms|s)\n", "run TIME\n", out).replace(str(o), "OUT")
    assert got == BDD
    assert "\r" not in err  # no progress line when stderr is not a terminal


@pytest.mark.integration
def test_fold_cuts_the_table_above_the_limit_and_full_prints_it(data_dir, tmp_path, capsys,
                                                                 monkeypatch):
    from foldpath.cli import fold as cli_fold

    assert cli_fold.SHORT_ABOVE_HELP == output.SHORT_ABOVE
    monkeypatch.setattr(output, "SHORT_ABOVE", 2)  # 1BDD's three helices are "many"
    o = tmp_path / "o"
    short, _ = _fold(["fold", data_dir / "1BDD.pdb", "--out", o, *THESIS_ATTRACTION], capsys)
    assert "Names (Regions)" not in short and "Formation table: 3 elements (3 helices" in short
    assert f"{o}/formation_table.csv" in short and "Sequence: α1, α3, α2, α2-α3, α1-α3" in short
    full, _ = _fold(["fold", data_dir / "1BDD.pdb", "--out", o, "--full", *THESIS_ATTRACTION], capsys)
    assert "Names (Regions)  α1 (10-19)" in full and "Formation table:" not in full
    assert len(full.splitlines()) > len(short.splitlines()) - 1


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_line_updates_in_place_on_a_terminal_only():
    from foldpath.cli.options import ProgressLine

    tty = _Tty()
    with ProgressLine(tty, after=0.0, every=60, width=200) as line:
        line("forward flow ended stalled at 4.20 Å after 900 work steps; unfolding from the native")
        line("unfolding phase 1 (plain): stalled, 300 steps, γ 12.5 deg² from the start; 5000 of 20000 work steps")
    text = tty.getvalue()
    assert "\n" not in text and text.count("\r") >= 3
    assert "unfolding phase 2" in text and "phase 1 (plain): stalled, 300 steps, γ 12.5 deg²" in text
    assert "forward flow stalled at 4.20 Å after 900 work steps" in text
    assert text.endswith("\r\x1b[K")  # erased at the end: what follows starts on a clean line
    plain = io.StringIO()
    with ProgressLine(plain, after=0.0) as line:
        line("forward flow ended stalled at 4.20 Å after 900 work steps")
    assert plain.getvalue() == ""
    quiet = _Tty()
    with ProgressLine(quiet, enabled=False, after=0.0) as line:
        line("forward flow ended stalled at 4.20 Å after 900 work steps")
    assert quiet.getvalue() == ""


def _row(pdb, **kw):
    from foldpath.comparison import CompareRow

    return CompareRow(pdb=pdb, p=60, dof=115, sequence=["a1", "a2"], status="converged",
                      rmsd=0.2, **kw)


def test_compare_drops_the_thesis_columns_for_proteins_the_thesis_does_not_have():
    from foldpath.comparison import markdown_table

    alone = markdown_table([_row("6MSM", note="not in Table 4.5")])
    head = alone.splitlines()[0]
    assert "thesis APF" not in head and "τ vs PRM" not in head and "thesis exp." not in head
    assert head.count("|") == alone.splitlines()[2].count("|") == 6
    assert head.startswith("| PDB | p (#DOF) | foldpath (extended start)")
    mixed = markdown_table([_row("6MSM"), _row("1BDD", thesis_apf="a1; a2", thesis_prm="a2; a1",
                                                experiment="a1")])
    head = mixed.splitlines()[0]
    assert "thesis APF" in head and "τ vs APF (n)" in head and "thesis exp." in head
    for line in mixed.splitlines()[:4]:
        assert line.count("|") == head.count("|")  # every row has every column


def test_compare_marks_a_pathway_the_fallback_made():
    """A row whose extended-start pathway is the fallback's (reversed unfolding) is marked and
    footnoted, since its order is the unfolding's and not the chosen attraction's."""
    import csv

    from foldpath.comparison import markdown_table, write_compare

    rows = [_row("1BDD", route="forward"), _row("1TEN", route="reversed-unfolding")]
    text = markdown_table(rows)
    body = text.splitlines()
    assert "| 1BDD | 60 (115) | α1, α2 |" in body[2] and "*" not in body[2]
    assert "| 1TEN | 60 (115) | α1, α2 * |" in body[3]
    assert any(line.startswith("\\* the fallback's pathway") for line in body)
    assert "fallback" not in markdown_table(rows[:1])  # no footnote when every path is forward
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        write_compare(rows, Path(tmp))
        with open(Path(tmp) / "compare.csv") as fh:
            got = [r["route"] for r in csv.DictReader(fh)]
    assert got == ["forward", "reversed-unfolding"]


def test_compare_says_how_many_starts_the_fallback_made():
    from foldpath.comparison import markdown_table

    row = _row("1TEN", route="forward", exp_score=0.5, exp_pairs=4, exp_starts=30,
               exp_starts_forward=26, exp_score_starts=0.5, exp_ci=(0.4, 0.6),
               exp_start_scores=[0.5] * 30)
    assert "0.50 [0.40, 0.60] (30 starts, 4 by the fallback)" in markdown_table([row])
    all_forward = _row("1TEN", exp_score=0.5, exp_pairs=4, exp_starts=30, exp_starts_forward=30,
                       exp_score_starts=0.5, exp_ci=(0.4, 0.6), exp_start_scores=[0.5] * 30)
    assert "(30 starts) |" in markdown_table([all_forward])


def test_compare_names_the_proteins_whose_starts_all_failed():
    """The pooled score over starts leaves out a protein with no scored start (every start an
    error or stuck); the summary line says which."""
    from foldpath.comparison import markdown_table

    kept = _row("1TEN", exp_score=0.5, exp_pairs=4, exp_starts=30, exp_starts_forward=30,
                exp_score_starts=0.5, exp_ci=(0.4, 0.6), exp_start_scores=[0.5] * 30)
    gone = _row("1FKI", exp_score=1.0, exp_pairs=1, exp_starts=0, exp_starts_forward=0,
                exp_score_starts=float("nan"), exp_ci=(float("nan"), float("nan")),
                exp_start_scores=[float("nan")] * 30)
    line = [ln for ln in markdown_table([kept, gone]).splitlines()
            if ln.startswith("Over perturbed starts")][0]
    assert line.endswith("(left out, no start scored: 1FKI)")
    assert "left out" not in markdown_table([kept])
