import base64
import io
import json
import math
from html.parser import HTMLParser

import numpy as np
import pytest

from foldpath.cli import main
from foldpath.comparison import kendall_agreement, parse_order
from foldpath.protein import FoldParams, apply_regions, fold


@pytest.fixture(scope="module")
def fold_dir(tmp_path_factory, data_dir):
    out = tmp_path_factory.mktemp("f") / "bdd"
    assert main(["fold", str(data_dir / "1BDD.pdb"), "--preset", "thesis", "--plots", "--out", str(out), "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def batch_dir(tmp_path_factory, data_dir):
    out = tmp_path_factory.mktemp("b") / "batch"
    assert main(["batch", str(data_dir / "1BDD.pdb"), "--starts", "6", "--workers", "1", "--out", str(out), "--quiet"]) == 0
    return out


@pytest.mark.integration
def test_fold_plots_are_written_and_sane(fold_dir):
    import matplotlib.image as mpimg

    for name in ("contact_map", "snapshots", "time_series", "contact_formation"):
        png = fold_dir / f"{name}.png"
        assert png.stat().st_size < 1_000_000 and (fold_dir / f"{name}.svg").exists()
        img = mpimg.imread(png)
        assert img.shape[0] > 200 and img.shape[1] > 200
        assert img[..., :3].std() > 0.05  # not a blank canvas


@pytest.mark.integration
def test_plot_functions_headless_with_labels(chains):
    from foldpath.plot import FoldRecord, contact_formation, contact_map, snapshots, time_series

    res = fold(apply_regions(chains("1BDD"), preset="thesis"), FoldParams(min_separation=2))
    rec = FoldRecord.from_result(res)
    fig = contact_map(rec)
    assert fig.axes[0].get_xlabel() == "residue index i"
    fig = time_series(rec)
    assert [a.get_ylabel() for a in fig.axes] == ["γ (deg²)", "log β (ln Å²)", "φ̌", "k"]
    assert len(fig.axes[0].lines[0].get_xdata()) == res.steps + 1
    fig = contact_formation(rec)
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    # the elements in chain order, then the pairs that have native contacts by (first, second)
    assert labels == ["α1", "α2", "α3", "α1-α3", "α2-α3"]
    assert len(snapshots(rec).axes) == 6


@pytest.mark.integration
def test_plot_command_from_files_matches_live_record(fold_dir, chains):
    from foldpath.plot import FoldRecord

    rec = FoldRecord.from_dir(fold_dir)
    s = json.loads((fold_dir / "summary.json").read_text())
    assert len(rec.frames) == s["steps"] + 1
    np.testing.assert_allclose(rec.native, chains("1BDD").coords, atol=1e-3)
    assert main(["plot", str(fold_dir), "--quiet"]) == 0


class _Imgs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.srcs, self.text = [], []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.srcs.append(dict(attrs)["src"])

    def handle_data(self, data):
        self.text.append(data)


@pytest.mark.integration
def test_report_embeds_decodable_figures_and_matches_summary(fold_dir, batch_dir, tmp_path):
    import matplotlib.image as mpimg

    out = tmp_path / "report"
    assert main(["report", str(fold_dir), str(batch_dir), "--out", str(out)]) == 0
    p = _Imgs()
    p.feed((out / "report.html").read_text())
    assert len(p.srcs) == 5 + 3  # fold: 4 thesis figures and the profile; batch: bars, γ, profile
    for src in p.srcs:
        assert src.startswith("data:image/png;base64,")
        img = mpimg.imread(io.BytesIO(base64.b64decode(src.split(",", 1)[1])), format="png")
        assert img.size > 0
    text = " ".join(p.text)
    s = json.loads((fold_dir / "summary.json").read_text())
    assert f"{s['final_rmsd']:.3f}" in text and str(s["steps"]) in text
    assert ", ".join(s["sequence_pretty"]) in text
    b = json.loads((batch_dir / "summary.json").read_text())
    assert str(b["n_starts"]) in text
    assert text.count("Formation profile") == 2  # the fold's and the batch's tables
    md = (out / "report.md").read_text()
    for line in md.splitlines():
        if line.startswith("!["):
            assert (out / line.split("(", 1)[1].rstrip(")")).exists()


def test_kendall_agreement_by_hand():
    assert kendall_agreement(["a", "b", "c"], parse_order("a; b; c")) == (1.0, 3)
    assert kendall_agreement(["c", "b", "a"], parse_order("a; b; c"))[0] == pytest.approx(-1.0)
    tau, n = kendall_agreement(["a", "b", "x"], parse_order("a; b; c"))
    assert n == 2 and tau == 1.0  # x and c are in one sequence only: left out
    assert math.isnan(kendall_agreement(["a"], parse_order("a; b"))[0])
    tau, _ = kendall_agreement(["a", "b", "c", "d"], parse_order("a|b; c|d"))  # ties: τ-b
    assert 0 < tau < 1


@pytest.mark.integration
def test_compare_command(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", "1BDD", "1GB1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "α1, β3-β4, β1-β2, β1-β4" in text
    import csv

    rows = {r["pdb"]: r for r in csv.DictReader(open(out / "compare.csv"))}
    assert float(rows["1GB1"]["tau_apf"]) == pytest.approx(1.0)
    assert (out / "compare.md").exists()
