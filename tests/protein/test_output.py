"""The files a fold writes (foldpath/protein/output.py), read back by independent readers
(Biopython for the PDB files, the csv module for the tables) and compared with the FoldResult in
memory; the profile against a plain loop over the contacts; the folder's atomic replacement."""

import csv
import json
import math
import warnings

import numpy as np
import pytest

from foldpath.protein import FoldParams, fold, load_chain
from foldpath.protein import output as O
from foldpath.protein import pdbtext


@pytest.fixture(scope="module")
def folded(chains, tmp_path_factory):
    res = fold(chains("1A2P"), FoldParams(frame_stride=25))  # escapes kept and rolled back
    assert {e["accepted"] for e in res.run.escapes} == {True, False}
    out = O.write_fold_files(res, tmp_path_factory.mktemp("o") / "1a2p")
    return res, out


def _rows(path):
    with open(path) as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def _models(path):
    from Bio.PDB import PDBParser

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = PDBParser(QUIET=True).get_structure("x", path)
    return [np.array([a.coord for a in m.get_atoms()], dtype=float) for m in s], s


def test_pdb_files_hold_the_native_and_every_stored_frame(folded):
    res, out = folded
    ch = res.chain
    (native,), s = _models(out / "native.pdb")
    np.testing.assert_allclose(native, ch.coords, atol=5.1e-4)  # %8.3f
    ids = [f"{r.id[1]}{r.id[2].strip()}" for r in s[0].get_residues()]
    assert ids == list(ch.residue_ids) and [r.get_resname() for r in s[0].get_residues()] == list(ch.residue_names)
    frames, _ = _models(out / "trajectory.pdb")
    want = res.trajectory()
    assert len(frames) == len(res.run.frames) == len(want) > 2
    np.testing.assert_allclose(np.stack(frames), want, atol=5.1e-4)
    steps = [int(l.split()[-1]) for l in open(out / "trajectory.pdb") if l.startswith("REMARK   2 STEP")]
    assert steps == list(res.run.frame_steps) and steps[1] == 25


WIDE = [-999.9995, -999.99949, -1000.0, -1234.5, -1234.565, -9999.994, -9999.996, 9999.9995,
        10000.0, 12345.675, 99999.994, 99999.996, -99999.94, 999999.94, -5000.005, 50000.005,
        -50000.05, 500000.05, -999.9996, 9999.9996]
EDGES = [0.0, -0.0, 0.0005, -0.0005, 0.00049999, 2.5e-4, -2.5e-4, 1.0005, 2.0005, 9.9995, -9.9995,
         0.1235, 12.3455, 999.9994, 999.9996, -999.9994, 9999.9994, 1e-300, -1e-300, 123.4565]


def _field(v):
    """A PDB coordinate field as the PDB format has it: %8.3f, fewer decimals where that does
    not fit eight characters."""
    for d in (3, 2, 1):
        text = "%8.*f" % (d, v)
        if len(text) == 8:
            return text
    return "%8.3f" % v


def test_pdb_coordinates_are_percent_formatting_byte_for_byte():
    rng = np.random.default_rng(3)
    values = np.concatenate([EDGES, WIDE, rng.normal(0, 40, 20000), rng.uniform(-999.9, 9999.9, 20000),
                             np.round(rng.uniform(-900, 900, 20000), 4),  # many exact halves
                             rng.uniform(-99999.9, 999999.9, 20000),
                             np.round(rng.uniform(-9000, 90000, 20000), 3)])
    got = pdbtext.pdb_coordinates(values.reshape(-1, 4, 5)).reshape(-1, 8)
    want = [_field(v) for v in values]
    assert [bytes(r).decode() for r in got] == want
    assert [pdbtext.pdb_coordinate(v) for v in values] == want
    inside = (values > -999.9995) & (values < 9999.9995)
    assert [w for w, i in zip(want, inside) if i] == ["%8.3f" % v for v in values[inside]]
    for wide in (1e6, -1e5, np.nan, np.inf):
        assert pdbtext.pdb_coordinates(np.array([1.0, wide])) is None


def test_far_coordinates_keep_their_columns_for_other_readers(chains, tmp_path):
    """A long chain's early frames lie beyond −999.9995 Å, where %8.3f takes nine characters and
    runs into the next field: those are written with fewer decimals, and Biopython's parser (the
    fixed PDB columns) reads every coordinate back to their precision."""
    from Bio.PDB import PDBParser

    ch = chains("1BDD")
    far = ch.coords * 40.0 - 1500.0
    assert far.min() < -999.9995 and far.max() > 9999.9995 - 2e4
    O._write_models(tmp_path / "far.pdb", ch, [ch.coords, far], [0, 1], "R")
    models = list(PDBParser(QUIET=True).get_structure("t", tmp_path / "far.pdb"))
    got = np.array([a.coord for a in models[1].get_atoms()])
    np.testing.assert_allclose(got, far, atol=0.0051)
    np.testing.assert_allclose(np.array([a.coord for a in models[0].get_atoms()]), ch.coords,
                               atol=0.00051)


def test_trajectory_text_is_the_plain_formatting(chains, tmp_path):
    """The column layout against formatting every line with Python's %, a model that does not
    fit %8.3f included (fewer decimals there)."""
    ch = chains("1BDD")
    rng = np.random.default_rng(0)
    models = [ch.coords + rng.normal(0, s, ch.coords.shape) for s in (0.0, 1.0, 30.0)] * 50
    models.insert(70, np.full(ch.coords.shape, -1234.5))
    O._write_models(tmp_path / "t.pdb", ch, iter(models), range(len(models)), "R", "HEADER\n")
    lines = ["REMARK   1 R\n", "HEADER\n"]
    for m, x in enumerate(models, start=1):
        lines += [f"MODEL     {m:4d}\n", f"REMARK   2 STEP {m - 1}\n"]
        for i, (rid, name) in enumerate(zip(ch.residue_ids, ch.residue_names)):
            lines.append(f"ATOM  {i + 1:5d}  CA  {name:>3s} {ch.chain_id}{int(rid):4d}    "
                         f"{_field(x[i, 0])}{_field(x[i, 1])}{_field(x[i, 2])}  1.00  0.00           C\n")
        lines.append("TER\nENDMDL\n")
    assert (tmp_path / "t.pdb").read_text() == "".join(lines) + "END\n"


def test_series_csv_is_the_run_series(folded):
    res, out = folded
    rows = _rows(out / "series.csv")
    s = res.run.series
    assert [int(r["step"]) for r in rows] == list(range(res.steps + 1))
    for name in ("gamma", "log_beta", "log_phi_hat", "phi_check", "k"):
        got = np.array([float(r[name]) if r[name] else np.nan for r in rows])
        np.testing.assert_allclose(got, s[name], rtol=1e-9, equal_nan=True)  # 10 significant digits
    np.testing.assert_allclose([float(r["Q"]) for r in rows], s["Q"], atol=5e-7)
    assert [int(r["halvings"]) for r in rows] == [int(v) for v in s["halvings"]]
    kept = {e["step"]: e["strategy"] for e in res.run.escapes if e["accepted"]}
    assert kept and {int(r["step"]): r["escape"] for r in rows if r["escape"]} == kept


def test_contacts_csv_names_each_contacts_elements_and_first_step(folded):
    res, out = folded
    ch = res.chain
    rows = _rows(out / "contacts.csv")
    assert len(rows) == len(res.contacts)

    def element(i):  # the element holding residue i, by a loop over the elements' spans
        hits = [s.name for s in ch.sses if s.start <= i <= s.end]
        return hits[0] if hits else ""

    for r, (i, j), d, f in zip(rows, res.contacts, res.native_distance, res.run.first_step):
        assert (int(r["i"]), int(r["j"])) == (i + 1, j + 1)
        assert (r["res_i"], r["res_j"]) == (ch.residue_ids[i], ch.residue_ids[j])
        assert (r["element_i"], r["element_j"]) == (element(i), element(j))
        assert float(r["native_distance"]) == pytest.approx(np.linalg.norm(ch.coords[i] - ch.coords[j]), abs=6e-4)
        assert float(r["native_distance"]) == pytest.approx(d, abs=5.1e-4)
        assert r["first_step"] == ("" if f < 0 else str(f))


def test_formation_table_csv_and_the_printed_table_are_the_table(folded):
    res, out = folded
    names = [s.name for s in res.chain.sses]
    rows = _rows(out / "formation_table.csv")
    assert [r["element"] for r in rows] == names
    printed = O.format_table(res).splitlines()[1:]
    for a, (r, line) in enumerate(zip(rows, printed)):
        cells = line.split()[-len(names):]
        for b, name in enumerate(names):
            v = res.table[a, b]
            if math.isfinite(v):
                assert float(r[name]) == pytest.approx(v, abs=5e-4) and cells[b] == f"{v:.1f}"
            else:
                assert r[name] == "N/A" and cells[b] == "N/A"
    assert np.isfinite(res.table).any() and not np.isfinite(res.table).all()  # both cells occur


def test_profile_csv_against_a_plain_loop(folded):
    res, out = folded
    q = res.run.series["Q"]
    t_star = next(t for t in range(len(q)) if q[t] >= 0.5)
    assert f"(step {t_star})" in open(out / "profile.csv").readline()
    rows = _rows(out / "profile.csv")
    for i, r in enumerate(rows):
        mine = [f for (a, b), f in zip(res.contacts, res.run.first_step) if i in (a, b)]
        assert int(r["n_contacts"]) == len(mine)
        if not mine:
            assert r["fraction"] == ""
        else:
            want = sum(0 <= f <= t_star for f in mine) / len(mine)
            assert float(r["fraction"]) == pytest.approx(want, abs=5e-7)
    assert any(r["fraction"] == "" for r in rows) and any(r["fraction"] not in ("", "0.000000", "1.000000") for r in rows)


def test_summary_json_counts_what_the_run_recorded(folded):
    res, out = folded
    s = json.loads((out / "summary.json").read_text())
    assert (s["status"], s["steps"], s["n_residues"]) == (res.status, res.steps, res.chain.n_residues)
    assert s["contacts_formed"] == int(np.sum(res.run.first_step >= 0))
    assert s["n_contacts"] == len(res.contacts)
    assert s["n_escape_attempts"] == len(res.run.escapes) > s["n_escapes"]
    assert s["n_escapes"] == sum(e["accepted"] for e in res.run.escapes) > 0
    assert s["final_Q"] == pytest.approx(res.run.series["Q"][-1])
    assert s["motion"]["max_bead_move"] == pytest.approx(np.nanmax(res.run.series["max_move"][1:]))
    assert s["motion"]["max_bead_move"] <= s["motion"]["bead_cap"] + 1e-9
    names = [x.name for x in res.chain.sses]
    for a in range(len(names)):
        for b in range(a, len(names)):
            v = s["table"][names[a] if a == b else f"{names[a]}-{names[b]}"]
            assert (v is None) == (not math.isfinite(res.table[a, b]))
            assert v is None or v == pytest.approx(res.table[a, b], abs=5e-4)


def test_a_synthetic_native_keeps_its_helices_through_its_pdb(chains, tmp_path):
    ch = chains("1BDD")
    O.write_chain_pdb(ch, tmp_path / "n.pdb")
    back = load_chain(tmp_path / "n.pdb")
    helices = lambda c: [(s.start, s.end) for s in c.sses if s.kind == "helix"]  # noqa: E731
    assert helices(back) == helices(ch) and len(helices(ch)) == 3
    np.testing.assert_allclose(back.coords, ch.coords, atol=5.1e-4)


def test_atomic_dir_replaces_the_folder_whole_or_leaves_it(tmp_path):
    target = tmp_path / "res"
    target.mkdir()
    (target / "summary.json").write_text("old")  # an earlier result
    with pytest.raises(RuntimeError):
        with O.atomic_dir(target) as tmp:
            (tmp / "new.txt").write_text("half")
            raise RuntimeError("interrupted")
    assert [p.name for p in tmp_path.iterdir()] == ["res"]  # no temporary folder left behind
    assert [p.name for p in target.iterdir()] == ["summary.json"]
    with O.atomic_dir(target) as tmp:
        (tmp / "new.txt").write_text("whole")
    assert [p.name for p in tmp_path.iterdir()] == ["res"]
    assert [p.name for p in target.iterdir()] == ["new.txt"]


def test_atomic_dir_never_replaces_a_file_or_a_folder_of_the_users(tmp_path, monkeypatch):
    """Found by the sweep on real entries: --out naming a folder of other files deleted them (the
    folder is replaced whole), --out naming a file turned it into a folder and left the file as
    a hidden .NAME.old-PID beside it, and --out . was a traceback leaving the hidden temporary
    folder behind."""
    from foldpath.errors import ParameterError

    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    afile = tmp_path / "afile"
    afile.write_text("keep")
    for target, text in ((mine, "did not write"), (afile, "is a file")):
        with pytest.raises(ParameterError, match=text):
            with O.atomic_dir(target) as tmp:
                (tmp / "summary.json").write_text("new")
    monkeypatch.chdir(mine)
    with pytest.raises(ParameterError, match="did not write"):
        with O.atomic_dir("."):
            pass
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "mine"]
    assert [p.name for p in mine.iterdir()] == ["notes.txt"] and afile.read_text() == "keep"
    (tmp_path / "empty").mkdir()
    monkeypatch.chdir(tmp_path / "empty")  # an empty folder, named ".", is replaced
    with O.atomic_dir(".") as tmp:
        (tmp / "summary.json").write_text("new")
    assert (tmp_path / "empty" / "summary.json").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "empty", "mine"]


@pytest.mark.parametrize("seconds, text", [(0.0, "0.0 ms"), (0.99994, "999.9 ms"), (1.0, "1.0 s"), (124.26, "124.3 s")])
def test_format_seconds(seconds, text):
    assert O.format_seconds(seconds) == text


def test_a_file_written_whole_replaces_its_target_or_leaves_nothing(tmp_path):
    """files.exclusive_beside: the new file gets the usual permissions and replaces the target
    only when the block ends without an error; a link planted under its name is never
    followed (the name is fresh and created exclusively)."""
    import os

    from foldpath.files import exclusive_beside

    target = tmp_path / "t.pdb"
    target.write_text("old")
    umask = os.umask(0o022)
    try:
        with exclusive_beside(target) as tmp:
            assert tmp.parent == tmp_path and tmp.name.startswith(".t.pdb.") and tmp.read_text() == ""
            tmp.write_text("new")
    finally:
        os.umask(umask)
    assert target.read_text() == "new" and target.stat().st_mode & 0o777 == 0o644
    with pytest.raises(RuntimeError):
        with exclusive_beside(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("stop")
    assert target.read_text() == "new" and sorted(f.name for f in tmp_path.iterdir()) == ["t.pdb"]
    with pytest.raises(OSError):
        with exclusive_beside(tmp_path / "no" / "t.pdb"):
            pass
