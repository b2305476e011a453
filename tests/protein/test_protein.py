import numpy as np
import pytest

from foldpath.errors import SelectionError
from foldpath.protein import (
    FoldParams,
    apply_regions,
    fold,
    formation_sequence,
    formation_table,
    load_chain,
    native_contacts,
    pretty,
)
from foldpath.protein.structure import SSE, sses_from_ranges

THESIS_FIVE = ["1BDD", "1GB1", "1SRL", "1SHG", "1UBQ"]


from foldpath.protein.energetics import THESIS

THESIS_RULE = dict(bead_cap=0.0)  # the thesis's step rule (--motion thesis, --preset thesis)


@pytest.mark.parametrize("motion", [THESIS_RULE, {}], ids=["thesis-rule", "continuous"])
def test_protein_a_gives_table_4_1(chains, motion):
    ch = apply_regions(chains("1BDD"), preset="thesis")
    for sep in (2, 3):  # either contact rule gives Table 4.1's order, under either step rule
        res = fold(ch, FoldParams(min_separation=sep, **THESIS, **motion))
        assert res.status == "converged" and res.final_rmsd < 0.5
        names = [s.name for s in ch.sses]
        seq = [pretty(s) for s in res.sequence]
        if not motion and sep == 3:  # continuous motion: α1 and α3 form within 0.1 step (a tie)
            t = res.table_dict()
            assert abs(t["a1"] - t["a3"]) < 1.0 and set(seq[:2]) == {"α1", "α3"}
            seq[:2] = ["α3", "α1"]
        assert seq == ["α3", "α1", "α2", "α2-α3", "α1-α3"]
        assert np.isnan(res.table[names.index("a1"), names.index("a2")])  # α1-α2 is N/A
    if motion:
        assert abs(res.steps - 193) <= 5  # the thesis rule's path, measured
    else:
        assert res.run.series["max_move"][1:].max() <= 1.0 + 1e-9


@pytest.mark.parametrize("motion", [THESIS_RULE, {}], ids=["thesis-rule", "continuous"])
def test_protein_g_pair_order_of_table_4_5(chains, motion):
    ch = apply_regions(chains("1GB1"), preset="thesis")
    res = fold(ch, FoldParams(min_separation=2, **THESIS, **motion))  # what --preset thesis uses
    pairs = [s for s in res.sequence if s in ("b3-b4", "b1-b2", "b1-b4")]
    assert pairs == ["b3-b4", "b1-b2", "b1-b4"]
    assert "a" in res.sequence


@pytest.mark.parametrize("pid", THESIS_FIVE)
def test_thesis_proteins_fold_from_extended(chains, pid):
    res = fold(chains(pid))
    assert res.status == "converged" and res.route["kind"] == "forward"
    assert res.final_rmsd < 0.5
    thesis = fold(chains(pid), FoldParams(**THESIS))
    assert thesis.status == "converged" and thesis.final_rmsd < 0.5
    assert not thesis.run.escapes  # under the thesis's attraction they never stall


def test_ubiquitin_order_as_table_4_5(chains):
    res = fold(chains("1UBQ"), FoldParams(**THESIS))
    pairs = [s for s in res.sequence if "-" in s]
    assert pairs[:5] == ["b3-b4", "b1-b2", "b3-b5", "b1-b5", "a1-b4"]


def test_strand_merging_follows_spec(chains):
    g = chains("1GB1")  # SHEET lists 2-4 and 7-8 in different sheets: one strand
    assert [(s.name, g.residue_ids[s.start], g.residue_ids[s.end]) for s in g.sses if s.kind == "strand"] == [
        ("b1", "2", "8"), ("b2", "13", "19"), ("b3", "42", "46"), ("b4", "51", "55")]
    u = chains("1UBQ")  # the 1-7 / 10-17 hairpin pairs in one sheet: two strands
    assert [u.residue_ids[s.start] for s in u.sses if s.kind == "strand"] == ["1", "10", "40", "48", "64"]
    assert [s.name for s in sses_from_ranges([("b", 0, 4), ("b", 7, 9), ("a", 12, 20)], 30)] == ["a1", "b1"]


def test_regions_override_and_errors(chains):
    ch = chains("1BDD")
    c2 = apply_regions(ch, regions="a1=10-19,a2=25-37")
    assert [(s.name, s.start, s.end) for s in c2.sses] == [("a1", 9, 18), ("a2", 24, 36)]
    with pytest.raises(SelectionError):
        apply_regions(ch, regions="a1=200-210")
    with pytest.raises(SelectionError):
        apply_regions(ch, regions="nonsense")
    other = apply_regions(chains("1UBQ"), preset="thesis")
    assert other.sse_source == "file records" and other.notes
    with pytest.raises(SelectionError, match="ends before it starts"):
        apply_regions(ch, regions="a1=19-10")
    assert not any("--regions" in n for n in c2.notes)  # inside the chain: no note
    assert not any("--regions" in n for n in apply_regions(ch, regions="a1=09-019").notes)
    past = apply_regions(ch, regions="a1=50-70, a2 = 10-19")  # 1BDD's residues are 1-60
    assert [(s.name, s.start, s.end) for s in past.sses] == [("a1", 49, 59), ("a2", 9, 18)]
    assert [n for n in past.notes if "--regions" in n] == [
        "--regions beyond the chain's residues, taken as the residues there: a1=50-70 as 50-60"]
    shared = apply_regions(ch, regions="a1=10-19,a2=15-30,a3=40-45,a4=29-41")
    assert [n for n in shared.notes if "--regions" in n] == [
        "--regions overlap, a residue in several counts for the last of them: a1 and a2 share "
        "15-19 (a2's), a2 and a4 share 29-30 (a4's), a3 and a4 share 40-41 (a4's)"]
    from foldpath.protein.contacts import element_of

    owner = element_of(ch.n_residues, shared.sses)
    assert owner[14] == 1 and owner[13] == 0 and owner[39] == 3 and owner[41] == 2  # the later's
    three = apply_regions(ch, regions="a1=10-20,a2=15-25,a3=12-30")
    note = next(n for n in three.notes if "overlap" in n)
    assert note.endswith("a1 and a3 share 12-14 (a3's), a1, a2 and a3 share 15-20 (a3's), "
                         "a2 and a3 share 21-25 (a3's)")
    owner = element_of(ch.n_residues, three.sses)
    assert set(owner[11:30]) == {2}  # every shared residue is a3's, as the note says


def test_formation_table_and_sequence_by_hand():
    sses = [SSE("a1", 0, 3), SSE("a2", 6, 9)]
    contacts = np.array([[0, 3], [6, 9], [2, 7], [1, 8]])
    first = np.array([10, 5, 20, -1])
    mean, count, formed = formation_table(contacts, first, sses, 10)
    assert mean[0, 0] == 10 and mean[1, 1] == 5 and mean[0, 1] == 20
    assert count[0, 1] == 2 and formed[0, 1] == 1
    assert formation_sequence(mean, sses) == ["a2", "a1", "a1-a2"]


def test_formation_order_invariant_to_renumbering(chains, tmp_path, data_dir):
    from foldpath.protein import load_chain

    text = (data_dir / "1BDD.pdb").read_text().splitlines(keepends=True)
    out = []
    for line in text:
        if line.startswith(("ATOM  ", "HETATM", "HELIX ")):
            if line.startswith("HELIX "):
                a, b = int(line[21:25]) + 100, int(line[33:37]) + 100
                line = line[:21] + f"{a:4d}" + line[25:33] + f"{b:4d}" + line[37:]
            else:
                line = line[:22] + f"{int(line[22:26]) + 100:4d}" + line[26:]
        out.append(line)
    f = tmp_path / "renum.pdb"
    f.write_text("".join(out))
    a, b = fold(chains("1BDD")), fold(load_chain(f))
    assert b.chain.residue_ids[0] == "101"
    assert a.sequence == b.sequence
    np.testing.assert_array_equal(a.run.first_step, b.run.first_step)


def test_native_contacts_definition(chains):
    ch = chains("1BDD")
    c = native_contacts(ch.coords, 7.0, 3)
    d = np.linalg.norm(ch.coords[c[:, 0]] - ch.coords[c[:, 1]], axis=1)
    assert (d < 7).all() and (c[:, 1] - c[:, 0] >= 3).all()
    full = np.linalg.norm(ch.coords[:, None] - ch.coords[None], axis=2)
    i, j = np.triu_indices(len(full), 3)
    assert len(c) == int((full[i, j] < 7).sum())


def test_start_from_pdb_and_from_native(chains):
    ch = chains("1GB1")
    res = fold(ch, start=ch)  # already native
    assert res.status == "converged" and res.steps == 0 and res.final_rmsd < 1e-6
    res = fold(chains("2GB1"), start=ch)
    assert res.status == "converged" and res.final_rmsd < 0.5


def _rewrite(src, dst, edit):
    lines = src.read_text().splitlines(keepends=True)
    dst.write_text("".join(edit(l) if l.startswith("ATOM") else l for l in lines))
    return dst


def test_two_chains_fold_as_one_joined_chain(data_dir, tmp_path):
    from foldpath.protein import load_chain

    def split(line):  # residues 31-60 become chain B, numbered 1-30
        n = int(line[22:26])
        return line if n <= 30 else line[:21] + "B" + f"{n - 30:4d}" + line[26:]

    f = _rewrite(data_dir / "1BDD.pdb", tmp_path / "ab.pdb", split)
    ref = load_chain(data_dir / "1BDD.pdb")
    ab = load_chain(f, chain="A,B")
    assert ab.chain_id == "A,B" and ab.n_residues == 60
    np.testing.assert_allclose(ab.coords, ref.coords)
    (join,) = ab.breaks
    assert (join.kind, join.index, join.left, join.right) == ("join", 29, "A:30", "B:1")
    assert abs(join.length - np.linalg.norm(ref.coords[30] - ref.coords[29])) < 1e-9
    assert ab.positions[30] - ab.positions[29] > 1000  # never a local pair across a join
    res = fold(ab)
    assert res.status == "converged" and res.final_rmsd < 0.5
    assert load_chain(f, chain="A").n_residues == 30


def test_unk_residues_are_residues_of_unknown_type(data_dir, tmp_path):
    from foldpath.protein import load_chain

    def unk(line):
        return line[:17] + "UNK" + line[20:] if 10 <= int(line[22:26]) <= 12 else line

    ch = load_chain(_rewrite(data_dir / "1BDD.pdb", tmp_path / "unk.pdb", unk))
    ref = load_chain(data_dir / "1BDD.pdb")
    assert ch.n_residues == 60 and ch.sequence[9:12] == "XXX"
    assert ch.sequence[:9] == ref.sequence[:9] and any("UNK" in n for n in ch.notes)


def test_a_simulation_package_pdb_loads_like_the_deposited_file(data_dir, tmp_path):
    """CHARMM/NAMD write atom names flush left with no element columns (Biopython then reads
    "CA  " as calcium), a blank chain ID with a segment ID, and force-field residue names (HSD
    for histidine). Such a copy of 1UBQ gives the deposited file's C-alphas and sequence."""
    from foldpath.protein import load_chain

    def charmm(line):
        name = line[12:16].strip()
        res = "HSD" if line[17:20] == "HIS" else line[17:20]
        return (line[:12] + f"{name:<4}" + line[16] + res + " " + " " + line[22:66]
                + "      UBQ ".ljust(12) + "\n")

    f = _rewrite(data_dir / "1UBQ.pdb", tmp_path / "charmm.pdb", charmm)
    assert "CA   MET" in f.read_text() and "HSD" in f.read_text()
    ch = load_chain(f)
    ref = load_chain(data_dir / "1UBQ.pdb")
    assert ch.n_residues == ref.n_residues == 76 and not ch.breaks
    assert ch.sequence == ref.sequence and "H" in ch.sequence
    np.testing.assert_array_equal(ch.coords, ref.coords)


def test_gap_positions_count_missing_residues(data_dir, tmp_path):
    from foldpath.protein import load_chain

    f = _rewrite(data_dir / "1BDD.pdb", tmp_path / "gap.pdb",
                 lambda l: "" if 30 <= int(l[22:26]) <= 33 else l)
    ch = load_chain(f)
    (b,) = ch.breaks
    assert (b.kind, b.missing, b.left, b.right) == ("gap", 4, "A:29", "A:34")
    assert ch.positions[b.index + 1] - ch.positions[b.index] == 5
    with pytest.raises(Exception, match="chain break"):
        load_chain(f, gaps="refuse")
    assert load_chain(f, gaps="longest").n_residues == 29


def _strip_records(src, dst):
    dst.write_text("".join(l for l in src.read_text().splitlines(keepends=True)
                           if not l.startswith(("HELIX", "SHEET"))))
    return dst


def _states(sses, p):
    s = np.array(["C"] * p)
    for e in sses:
        s[e.start:e.end + 1] = "H" if e.name.startswith("a") else "E"
    return s


@pytest.mark.parametrize("name", ["1UBQ", "1GB1", "1TEN", "2PTL", "1LMB"])
def test_elements_from_the_trace_agree_with_the_records(data_dir, tmp_path, name):
    """A file without HELIX/SHEET records gets its elements from the C-alpha trace (P-SEA's
    criteria, protein/sse.py); on the shipped files they agree with the records on ≥ 70 % of the
    residues, and every recorded helix of six or more residues is found."""
    from foldpath.protein import load_chain

    ref = load_chain(data_dir / f"{name}.pdb")
    ch = load_chain(_strip_records(data_dir / f"{name}.pdb", tmp_path / "bare.pdb"))
    assert ref.sse_source == "file records" and ch.sse_source == "the C-alpha trace"
    assert any("C-alpha trace" in n for n in ch.notes)
    p = ch.n_residues
    a, b = _states(ref.sses, p), _states(ch.sses, p)
    assert (a == b).mean() >= 0.70
    for e in ref.sses:
        if e.name.startswith("a") and e.end - e.start >= 5:
            assert (b[e.start:e.end + 1] == "H").mean() >= 0.6


def test_trace_elements_of_an_ideal_helix_and_a_lone_strand():
    """An ideal C-alpha helix (θ 91°, φ 50°, built by the checker's own NeRF) is one helix; an
    extended chain with no partner has no strand (a strand must pair)."""
    from pathcheck import build

    from foldpath.protein.sse import assign_from_trace

    p = 24
    helix = build(np.full(p - 1, 3.8), np.full(p - 2, np.radians(91.0)), np.full(p - 3, np.radians(50.0)))
    got = assign_from_trace(helix)
    assert [g[0] for g in got] == ["a"] and got[0][2] - got[0][1] >= p - 4
    flat = build(np.full(p - 1, 3.8), np.full(p - 2, np.radians(120.0)), np.full(p - 3, np.radians(-170.0)))
    assert assign_from_trace(flat) == []


def test_a_chain_without_any_element_says_so(data_dir, tmp_path):
    """Found on 1AS5 (a 24-residue conotoxin, no HELIX/SHEET records, none in its trace): the fold
    printed "elements from none" and no note said why the table was empty."""
    from foldpath.protein import load_chain

    ch = load_chain(_strip_records(data_dir / "1BDD.pdb", tmp_path / "bare.pdb"), residues="1-8")
    assert ch.sses == () and ch.sse_source == "none"
    assert any("no secondary-structure elements" in n and "--regions" in n for n in ch.notes)


def test_trace_angles_are_biopythons(data_dir):
    """The virtual bond angles and dihedrals the assignment reads are Biopython's calc_angle and
    calc_dihedral of the C-alphas (IUPAC sign: 1UBQ's helix near +50°)."""
    from Bio.PDB.vectors import Vector, calc_angle, calc_dihedral

    from foldpath.protein import load_chain
    from foldpath.protein.sse import _trace_measures

    x = np.asarray(load_chain(data_dir / "1UBQ.pdb").coords)
    r, a, d2, d3, d4 = _trace_measures(x)
    v = [Vector(*c) for c in x]
    for i in range(1, len(x) - 2):
        assert abs(r[i] - np.degrees(calc_angle(v[i - 1], v[i], v[i + 1]))) < 1e-9
        assert abs(a[i] - np.degrees(calc_dihedral(v[i - 1], v[i], v[i + 1], v[i + 2]))) < 1e-9
        assert abs(d3[i - 1] - np.linalg.norm(x[i + 2] - x[i - 1])) < 1e-12
    assert 40 < np.median(a[23:32]) < 60


def test_trace_elements_stop_at_a_bridged_break(data_dir, tmp_path):
    """1UBQ without records, residue 28 cut out of its helix (23-34): the gap is bridged, and the
    helix read from the trace is two elements, one on each side of the virtual link, not one
    across it (angles and distances across a link say nothing of the fold); the elements away
    from the cut are the uncut chain's."""
    from foldpath.protein import load_chain

    bare = _strip_records(data_dir / "1UBQ.pdb", tmp_path / "bare.pdb")
    cut = _rewrite(bare, tmp_path / "cut.pdb", lambda l: "" if int(l[22:26]) == 28 else l)
    ch, whole = load_chain(cut), load_chain(bare)
    assert ch.sse_source == "the C-alpha trace" and len(ch.breaks) == 1
    b = ch.breaks[0].index
    assert not any(e.start <= b < e.end for e in ch.sses)
    helices = [(e.start, e.end) for e in ch.sses if e.name.startswith("a")]
    assert len(helices) == 2 and helices[0][1] == b and helices[1][0] == b + 1
    assert len([e for e in whole.sses if e.name.startswith("a")]) == 1
    first = [(e.start, e.end) for e in ch.sses if e.end < 17]
    assert first == [(e.start, e.end) for e in whole.sses if e.end < 17] and first


def test_a_blank_chain_id_is_named_in_messages(data_dir, tmp_path):
    from foldpath.protein import load_chain

    f = _rewrite(data_dir / "1UBQ.pdb", tmp_path / "blank.pdb", lambda l: l[:21] + " " + l[22:])
    ch = load_chain(f)
    assert ch.chain_id.strip() == "" and ch.chain_label == "(blank)"
    assert load_chain(data_dir / "1UBQ.pdb").chain_label == "A"
    # found on 1MHR (blank chain ID): --chain " " was "no chain ''", so the chain could not be named
    for name in (" ", ""):
        np.testing.assert_array_equal(load_chain(f, chain=name).coords, ch.coords)
    with pytest.raises(SelectionError, match="no chain with a blank ID \\(chains: 'A'\\)"):
        load_chain(data_dir / "1UBQ.pdb", chain=" ")


def test_a_region_follows_the_file_order_where_numbers_do_not_rise(data_dir, tmp_path):
    """Numbers need not rise along a chain (a tag or domain numbered apart): a region from a
    higher number to a lower one is the run between them in file order."""
    lines = (data_dir / "1BDD.pdb").read_text().splitlines(keepends=True)
    moved = [l[:22] + f"{int(l[22:26]) + 100:4d}" + l[26:]
             if l.startswith("ATOM  ") and int(l[22:26]) <= 10 else l for l in lines]
    f = tmp_path / "renumbered.pdb"
    f.write_text("".join(moved))
    ch = apply_regions(load_chain(f), regions="a1=105-15")
    assert [(s.start, s.end) for s in ch.sses] == [(4, 14)]
    with pytest.raises(SelectionError, match="ends before it starts"):
        apply_regions(load_chain(f), regions="a1=30-20")
