"""The loader against hostile and odd inputs: a corpus of broken files, real odd entries,
altlocs, insertion codes, mmCIF, and fuzzed PDB text (never a traceback)."""

import gzip
import io
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foldpath.cli import main
from foldpath.errors import StructureError
from foldpath.protein import load_chain

SHARED = Path(__file__).resolve().parents[2] / "data"  # the shipped real entries (data/SOURCES.md)


def _lines(data_dir, pid="1BDD"):
    return (data_dir / f"{pid}.pdb").read_text().splitlines(keepends=True)


def _edit_ca(lines, resnum, fn):
    return [fn(l) if l.startswith("ATOM") and int(l[22:26]) == resnum and l[12:16] == " CA " else l for l in lines]


def _corpus(tmp, data_dir):
    t = _lines(data_dir)
    atoms = [l for l in t if l.startswith("ATOM")]
    r5 = [l for l in atoms if int(l[22:26]) == 5]
    dup = []
    for l in t:
        dup.append(l)
        if l is r5[-1]:
            dup += r5
    alt = []
    for l in t:
        if l.startswith("ATOM") and int(l[22:26]) == 10 and l[12:16] == " CA ":
            alt.append(l[:16] + "A" + l[17:54] + "  0.50" + l[60:])
            alt.append(l[:16] + "B" + l[17:30] + f"{float(l[30:38]) + 0.5:8.3f}" + l[38:54] + "  0.50" + l[60:])
        else:
            alt.append(l)
    ins = []
    for l in t:
        if l.startswith(("ATOM", "HETATM")):
            n = int(l[22:26])
            if n in (30, 31):
                l = l[:22] + "  29" + ("A" if n == 30 else "B") + l[27:]
            elif n > 31:
                l = l[:22] + f"{n - 2:4d}" + l[26:]
        ins.append(l)
    files = {
        "empty.pdb": "",
        "binary.pdb": bytes(range(256)) * 20,
        "html.pdb": "<!DOCTYPE html><html><head><title>404</title></head></html>\n",
        "truncated.pdb": "".join(t)[: "".join(t).index("ATOM     50") + 45],
        "hetatm_only.pdb": "HETATM    1 ZN    ZN A 101      1.000   2.000   3.000  1.00  0.00          ZN\nEND\n",
        "dna_only.pdb": "".join(f"ATOM  {i + 1:5d}  P    DA B{i + 1:4d}    {3.0 * i:8.3f}   0.000   0.000  1.00  0.00           P\n" for i in range(12)),
        "one_residue.pdb": "".join(l for l in t if not l.startswith("ATOM") or int(l[22:26]) == 1),
        "duplicate_atoms.pdb": "".join(dup),
        "nan.pdb": "".join(_edit_ca(t, 7, lambda l: l[:30] + "     nan     nan     nan" + l[54:])),
        "huge.pdb": "".join(_edit_ca(t, 7, lambda l: l[:30] + "99999.99" + l[38:])),
        "break.pdb": "".join(l for l in t if not (l.startswith("ATOM") and 20 <= int(l[22:26]) <= 22)),
        "altloc_equal.pdb": "".join(alt),
        "insertion_codes.pdb": "".join(ins),
        "gz.pdb.gz": gzip.compress("".join(t).encode()),
    }
    out = {}
    for name, content in files.items():
        f = tmp / name
        (f.write_bytes if isinstance(content, bytes) else f.write_text)(content)
        out[name] = f
    return out


# name → ("ok", chain, n, first id, last id) or ("error", substring)
EXPECT = {
    "empty.pdb": ("error", "empty file"),
    "binary.pdb": ("error", "binary"),
    "html.pdb": ("error", "HTML"),
    "truncated.pdb": ("error", "truncated"),
    "hetatm_only.pdb": ("error", "no protein chain"),
    "dna_only.pdb": ("error", "no protein chain"),
    "one_residue.pdb": ("error", "at least 5"),
    "duplicate_atoms.pdb": ("ok", "A", 60, "1", "60"),
    "nan.pdb": ("error", "non-finite"),
    "huge.pdb": ("error", "beyond"),
    "break.pdb": ("ok", "A", 57, "1", "60"),  # bridged by a virtual link (--gaps bridge)
    "altloc_equal.pdb": ("ok", "A", 60, "1", "60"),
    "insertion_codes.pdb": ("ok", "A", 60, "1", "58"),
    "gz.pdb.gz": ("ok", "A", 60, "1", "60"),
}
SHARED_EXPECT = {  # the real entries shipped in data/
    "1LMB.pdb": ("A"[:0] + "3", 87, "6", "92"),  # legacy format, DNA chains first
    "2PTL.pdb": ("A", 78, "1", "78"),  # NMR, 21 models
    "1BF4.pdb": ("A", 63, "2", "64"),  # DNA chains B, C listed first
    "1SHG.pdb": ("A", 57, "6", "62"),  # residues 1-5 missing
    "1A2P.pdb": ("A", 108, "3", "110"),  # altlocs, three chains
    "1TEN.pdb": ("A", 89, "803", "891"),  # altlocs, numbering from 803
}


@pytest.mark.integration
@pytest.mark.parametrize("name", sorted(EXPECT))
def test_corpus_through_the_cli(name, tmp_path, data_dir, capsys):
    path = _corpus(tmp_path, data_dir)[name]
    out = tmp_path / "out"
    code = main(["fold", str(path), "--out", str(out), "--max-steps", "20", "--escape", "none", "--quiet"])
    err = capsys.readouterr().err
    exp = EXPECT[name]
    if exp[0] == "error":
        assert code == 2 and len(err.strip().splitlines()) == 1 and exp[1] in err and str(path) in err
        assert not out.exists()
    else:
        assert code == 0, err
        s = json.loads((out / "summary.json").read_text())
        assert (s["chain"], s["n_residues"], s["residue_ids"][0], s["residue_ids"][-1]) == exp[1:]


def test_altloc_tie_takes_the_first_and_insertion_codes_are_kept(tmp_path, data_dir):
    files = _corpus(tmp_path, data_dir)
    ref = load_chain(data_dir / "1BDD.pdb")
    np.testing.assert_array_equal(load_chain(files["altloc_equal.pdb"]).coords, ref.coords)
    ins = load_chain(files["insertion_codes.pdb"])
    assert ins.residue_ids[27:31] == ("28", "29", "29A", "29B")


def _cli_summary(path, tmp, capsys):
    out = tmp / "out"
    code = main(["fold", str(path), "--out", str(out), "--max-steps", "5", "--escape", "none", "--quiet"])
    assert code == 0, capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    return s["chain"], s["n_residues"], s["residue_ids"][0], s["residue_ids"][-1]


@pytest.mark.integration
@pytest.mark.parametrize("name", sorted(SHARED_EXPECT))
def test_real_odd_entries_load_right_through_the_cli(name, tmp_path, capsys):
    assert _cli_summary(SHARED / name, tmp_path, capsys) == SHARED_EXPECT[name]


def test_altloc_highest_occupancy_wins():
    from Bio.PDB import PDBParser

    ch = load_chain(SHARED / "1A2P.pdb")
    s = PDBParser(QUIET=True).get_structure("x", SHARED / "1A2P.pdb")
    for res in s[0]["A"]:
        if "CA" in res and res["CA"].is_disordered():
            best = max(res["CA"].child_dict.values(), key=lambda a: a.occupancy)
            i = ch.residue_ids.index(str(res.id[1]))
            np.testing.assert_allclose(ch.coords[i], best.coord, atol=1e-3)


def _write_mmcif(src: Path, dst: Path, helices) -> None:
    from Bio.PDB import MMCIFIO, PDBParser

    io_ = MMCIFIO()
    io_.set_structure(PDBParser(QUIET=True).get_structure("1BDD", src))
    buf = io.StringIO()
    io_.save(buf)
    text = buf.getvalue()
    loop = ["loop_", "_struct_conf.conf_type_id", "_struct_conf.id", "_struct_conf.beg_auth_asym_id",
            "_struct_conf.beg_auth_seq_id", "_struct_conf.end_auth_seq_id", "_struct_conf.pdbx_PDB_helix_class"]
    for n, (a, b) in enumerate(helices, 1):
        loop.append(f"HELX_P HELX_P{n} A {a} {b} 1")
    dst.write_text(text + "#\n" + "\n".join(loop) + "\n#\n")


@pytest.mark.integration
def test_mmcif_and_gzipped_mmcif_load_like_pdb(tmp_path, data_dir, capsys):
    cif = tmp_path / "1BDD.cif"
    _write_mmcif(data_dir / "1BDD.pdb", cif, [(10, 19), (25, 37), (42, 55)])
    gz = tmp_path / "1BDD.cif.gz"
    gz.write_bytes(gzip.compress(cif.read_bytes()))
    ref = load_chain(data_dir / "1BDD.pdb")
    for f in (cif, gz):
        assert _cli_summary(f, tmp_path / f.name.replace(".", "_"), capsys) == ("A", 60, "1", "60")
        ch = load_chain(f)
        assert ch.residue_ids == ref.residue_ids
        np.testing.assert_allclose(ch.coords, ref.coords, atol=1e-3)
        assert [(s.name, s.start, s.end) for s in ch.sses] == [(s.name, s.start, s.end) for s in ref.sses]


# ------------------------------------------------------------------ fuzz


@pytest.mark.integration
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_fuzz_mutated_pdb_never_tracebacks(data, tmp_path_factory, capsys):
    pid = data.draw(st.sampled_from(["1BDD", "1GB1", "1SHG"]))
    root = Path(__file__).resolve().parents[2] / "data"
    lines = (root / f"{pid}.pdb").read_bytes().splitlines(keepends=True)
    ops = data.draw(st.lists(st.tuples(st.sampled_from(["flip", "delete", "dup", "cut", "junk"]),
                                       st.integers(0, len(lines) - 1), st.integers(0, 79),
                                       st.binary(min_size=1, max_size=8)), min_size=1, max_size=6))
    for op, i, col, junk in ops:
        i = min(i, len(lines) - 1)
        if not lines:
            break
        if op == "flip":
            b = bytearray(lines[i])
            if col < len(b):
                b[col] = (b[col] + 1 + junk[0]) % 256
            lines[i] = bytes(b)
        elif op == "delete":
            del lines[i]
        elif op == "dup":
            lines.insert(i, lines[i])
        elif op == "cut":
            lines = lines[: i + 1]
            lines[-1] = lines[-1][:col]
        else:
            lines.insert(i, junk + b"\n")
    tmp = tmp_path_factory.mktemp("fuzz")
    f = tmp / "mutant.pdb"
    f.write_bytes(b"".join(lines))
    out = tmp / "out"
    code = main(["fold", str(f), "--out", str(out), "--max-steps", "30", "--escape", "none", "--quiet"])
    err = capsys.readouterr().err
    assert code in (0, 2)
    if code == 2:
        assert len(err.strip().splitlines()) == 1 and not out.exists()
    else:
        assert (out / "summary.json").exists()


@pytest.mark.integration
def test_remark_350_out_of_order_folds_from_the_coordinates(tmp_path, data_dir, capsys):
    """Found by the fuzz test: Biopython's header parser raises UnboundLocalError when a REMARK 350
    'APPLY THE FOLLOWING TO CHAINS' line comes before its 'BIOMOLECULE:' line; the coordinates
    are sound, so the file folds as the plain one does."""
    text = (data_dir / "1BDD.pdb").read_text()
    bad = "REMARK 350 APPLY THE FOLLOWING TO CHAINS: A\n" + text
    f = tmp_path / "remark350.pdb"
    f.write_text(bad)
    assert main(["fold", str(f), "--out", str(tmp_path / "o"), "--quiet"]) == 0, capsys.readouterr().err
    assert "Traceback" not in capsys.readouterr().err
    assert load_chain(f).residue_ids == load_chain(data_dir / "1BDD.pdb").residue_ids


def _renumber_as_two_domains(text: str) -> str:
    """1BDD renumbered as 1AYE is (a propeptide numbered 1A-20A before a domain numbered 1-40):
    residues 1-20 become 1A-20A, residues 21-60 become 1-40, HELIX records likewise."""
    def new(n: int) -> str:  # "  10A" (columns 23-27)
        return f"{n:4d}A" if n <= 20 else f"{n - 20:4d} "

    out = []
    for line in text.splitlines(keepends=True):
        if line.startswith(("ATOM  ", "HETATM", "ANISOU", "TER   ")) and line[22:26].strip():
            line = line[:22] + new(int(line[22:26])) + line[27:]
        elif line.startswith("HELIX "):
            line = line[:21] + new(int(line[21:25])) + line[26:33] + new(int(line[33:37])) + line[38:]
        out.append(line)
    return "".join(out)


def test_numbers_that_restart_along_the_chain_map_records_and_ranges_in_file_order(tmp_path, data_dir):
    """Found on 1AYE (procarboxypeptidase: 4A-99A, then 1-309) and 1MH1 (a tag 1A-2A before 1):
    a record, --residues or --regions from 5 to 17 took every residue numbered between, so 5A-17A
    of the first domain too, and one helix spanned both domains."""
    from foldpath.protein import apply_regions

    f = tmp_path / "restart.pdb"
    f.write_text(_renumber_as_two_domains((data_dir / "1BDD.pdb").read_text()))
    ref = load_chain(data_dir / "1BDD.pdb")
    ch = load_chain(f)
    assert ch.residue_ids[:2] == ("1A", "2A") and ch.residue_ids[19:21] == ("20A", "1")
    np.testing.assert_array_equal(ch.coords, ref.coords)
    assert [(s.name, s.start, s.end) for s in ch.sses] == [(s.name, s.start, s.end) for s in ref.sses]
    part = load_chain(f, residues="5-17")  # the second domain's 5-17: 1BDD's 25-37
    np.testing.assert_array_equal(part.coords, ref.coords[24:37])
    assert load_chain(f, residues="3A-12A").residue_ids == tuple(f"{n}A" for n in range(3, 13))
    (h,) = apply_regions(ch, regions="h=5-17").sses
    assert (h.start, h.end) == (24, 36)


def _with_ligands_and_a_d_residue(text: str) -> str:
    """1BDD with residue 10 a D-amino acid (HETATM, a name outside the table) and, after TER, a
    free phenylalanine and an S-adenosylhomocysteine in chain A (HETATM, bonded to nothing)."""
    def het(name, num, atoms):
        return "".join(f"HETATM{9000 + k:5d}  {a:<3} {name} A{num:4d}    {x:8.3f}{y:8.3f}{z:8.3f}"
                       f"  1.00  0.00           {a[0]}\n" for k, (a, x, y, z) in enumerate(atoms))

    out = []
    for line in text.splitlines(keepends=True):
        if line.startswith("ATOM  ") and int(line[22:26]) == 10:
            line = "HETATM" + line[6:17] + "DGN" + line[20:]
        if line.startswith("END"):
            out.append(het("PHE", 101, [("N", 40.0, 0.0, 0.0), ("CA", 41.4, 0.0, 0.0), ("C", 42.0, 1.4, 0.0)]))
            out.append(het("SAH", 102, [("N", 0.0, 45.0, 0.0), ("CA", 0.0, 46.4, 0.0), ("C", 1.4, 47.0, 0.0)]))
        out.append(line)
    return "".join(out)


def test_ligands_named_like_amino_acids_are_left_out_and_bonded_unknown_residues_kept(tmp_path, data_dir):
    """Found on 1AMU, 1C1D (a free PHE substrate), 1D7P (a free CYS) and 1AF7, 1CBF, 1I1N (SAH,
    which Biopython's table names): each became a bead after a bridged 'chain break' of 20-40 Å
    (1I1N: '1074 residues missing'). And on 1UNO, a D,L peptide: its D-tyrosines (DTY, not in
    the table) were dropped, leaving 5 of 9 residues with 4 'chain breaks'."""
    f = tmp_path / "ligands.pdb"
    f.write_text(_with_ligands_and_a_d_residue((data_dir / "1BDD.pdb").read_text()))
    ref = load_chain(data_dir / "1BDD.pdb")
    ch = load_chain(f)
    assert ch.n_residues == 60 and ch.residue_ids == ref.residue_ids and not ch.breaks
    np.testing.assert_array_equal(ch.coords, ref.coords)
    assert ch.sequence == ref.sequence[:9] + "X" + ref.sequence[10:]
    assert any("ligands: PHE 101, SAH 102" in n for n in ch.notes)
    assert any("1 residue(s) of unknown type (X): DGN" in n for n in ch.notes)
    ca_only = tmp_path / "ca_only.pdb"  # no C or N atoms: bonded is C-alphas within 4.2 Å
    ca_only.write_text("".join(l for l in f.read_text().splitlines(keepends=True)
                               if not l.startswith(("ATOM", "HETATM")) or l[12:16] == " CA "))
    ch = load_chain(ca_only)
    assert ch.n_residues == 60 and not ch.breaks and ch.sequence[9] == "X"


def test_a_truncated_mmcif_file_is_an_error_not_a_shorter_chain(tmp_path, data_dir):
    """Found in the sweep: 4ZHL.cif cut mid-row (an interrupted download) folded 205 of its 247
    residues without a word; Biopython deals a loop's values out to its columns in turn. Cut
    further into the row, it was 'cannot parse structure (list index out of range)'."""
    cif = tmp_path / "whole.cif"
    _write_mmcif(data_dir / "1BDD.pdb", cif, [(10, 19)])
    text = cif.read_text()
    assert load_chain(cif).n_residues == 60
    for into_row in (5, 30):  # a last row of one value; of seven, half way through the atoms
        bad = tmp_path / f"cut{into_row}.cif"
        bad.write_text(text[:text.index("\nATOM", len(text) // 2) + into_row] + "\n")
        with pytest.raises(StructureError, match=f"cut{into_row}.cif: truncated or damaged mmCIF"):
            load_chain(bad)


def test_an_insertion_code_that_is_not_a_letter_is_not_a_traceback(tmp_path, data_dir):
    """Found by fuzzing the sweep's real entries: 1TIT with residue 53's insertion-code column
    holding '?' was a ValueError traceback (residue IDs were parsed as a number and a letter)."""
    lines = (data_dir / "1BDD.pdb").read_text().splitlines(keepends=True)
    f = tmp_path / "odd_icode.pdb"
    f.write_text("".join(l[:26] + "?" + l[27:] if l.startswith("ATOM") and int(l[22:26]) == 30 else l
                         for l in lines))
    ch = load_chain(f)
    assert ch.n_residues == 60 and ch.residue_ids[28:31] == ("29", "30?", "31")


@pytest.mark.parametrize("icode", ["1", "AB"])
def test_an_insertion_code_that_is_a_digit_or_longer_is_refused(tmp_path, data_dir, icode):
    """A digit would merge into the residue number (30 + '1' → residue 301); mmCIF can hold a
    code longer than PDB's one column. Both are refused by name, not misread."""
    if icode == "1":
        lines = (data_dir / "1BDD.pdb").read_text().splitlines(keepends=True)
        f = tmp_path / "digit.pdb"
        f.write_text("".join(l[:26] + icode + l[27:] if l.startswith("ATOM") and int(l[22:26]) == 30
                             else l for l in lines))
    else:
        text = (data_dir / "1FKI.cif").read_text()
        head, rows = text.split("_atom_site.pdbx_PDB_model_num", 1)
        cols = [c for c in re.findall(r"^_atom_site\.(\S+)", text, re.M)]
        k = cols.index("pdbx_PDB_ins_code")
        out = []
        for line in rows.splitlines(keepends=True):
            cells = line.split()
            if line.startswith("ATOM") and len(cells) == len(cols) and cells[cols.index("auth_seq_id")] == "20":
                cells[k] = icode
                line = " ".join(cells) + "\n"
            out.append(line)
        f = tmp_path / "long.cif"
        f.write_text(head + "_atom_site.pdbx_PDB_model_num" + "".join(out))
    with pytest.raises(StructureError, match=f"has the insertion code '{icode}'"):
        load_chain(f)


@pytest.mark.parametrize("how", ["cr", "crlf", "comment"])
def test_line_endings_and_a_leading_comment_read_as_the_plain_file(tmp_path, data_dir, how):
    """Old Mac line endings ("\\r" alone), Windows' ("\\r\\n") and a first line starting with
    '#' (mmCIF's comment mark, in a PDB file) give the chain the plain file gives."""
    text = (data_dir / "1BDD.pdb").read_text()
    f = tmp_path / f"{how}.pdb"
    if how == "comment":
        f.write_text("# written by hand\n" + text)
    else:
        f.write_bytes(text.replace("\n", "\r" if how == "cr" else "\r\n").encode())
    a, b = load_chain(f), load_chain(data_dir / "1BDD.pdb")
    assert a.residue_ids == b.residue_ids and np.array_equal(a.coords, b.coords)
    assert [s.name for s in a.sses] == [s.name for s in b.sses]


def test_a_header_biopython_cannot_parse_is_read_from_its_coordinates(tmp_path, data_dir):
    """REMARK 350 lines out of order make Biopython's header parser fail (an
    UnboundLocalError); the coordinates are sound, so the chain is read from them."""
    text = (data_dir / "1BDD.pdb").read_text()
    f = tmp_path / "remark350.pdb"
    f.write_text("REMARK 350   BIOMT1   1  1.000000  0.000000  0.000000        0.00000\n"
                 "REMARK 350 BIOMOLECULE: 1\n" + text[text.index("ATOM  "):])
    a, b = load_chain(f), load_chain(data_dir / "1BDD.pdb")
    assert a.residue_ids == b.residue_ids and np.array_equal(a.coords, b.coords)


def test_chains_laid_over_each_other_are_refused(tmp_path, data_dir):
    """Chain B a copy of chain A: joined, every C-alpha would sit on another (the radius would
    shrink to 0 Å); refused by name instead."""
    atoms = [l for l in (data_dir / "1BDD.pdb").read_text().splitlines(keepends=True)
             if l.startswith("ATOM")]
    f = tmp_path / "twice.pdb"
    f.write_text("".join(atoms) + "TER\n" + "".join(l[:21] + "B" + l[22:] for l in atoms) + "END\n")
    with pytest.raises(StructureError, match="A:1 and B:1 have C-alpha atoms only 0.00 Å apart"):
        load_chain(f, chain="A,B")
    assert load_chain(f, chain="B").n_residues == 60


def test_a_pipe_reads_and_a_device_is_refused_without_reading(tmp_path, data_dir):
    """A pipe (`<(zcat x.pdb.gz)`, /dev/stdin) is read like a file; /dev/zero would never end
    and a terminal would wait for typing, so a device is refused before any read."""
    import threading

    fifo = tmp_path / "pipe.pdb"
    os.mkfifo(fifo)
    text = (data_dir / "1BDD.pdb").read_bytes()
    writer = threading.Thread(target=lambda: fifo.write_bytes(text))
    writer.start()
    ch = load_chain(fifo)
    writer.join()
    assert ch.residue_ids == load_chain(data_dir / "1BDD.pdb").residue_ids
    with pytest.raises(StructureError, match="a device, not a structure file"):
        load_chain(Path("/dev/zero"))


def test_a_residue_number_used_twice_is_noted(data_dir, tmp_path):
    """The parser keeps one residue per number: a file that numbers two residues alike loses
    one, and the note says which number and where, instead of only a chain break."""
    lines = (data_dir / "1BDD.pdb").read_text().splitlines(keepends=True)
    renumbered = [l[:22] + "  10" + l[26:] if l.startswith("ATOM  ") and int(l[22:26]) == 11 else l
                  for l in lines]
    bad = tmp_path / "twice.pdb"
    bad.write_text("".join(renumbered))
    ch = load_chain(bad)
    assert ch.n_residues == load_chain(data_dir / "1BDD.pdb").n_residues - 1
    twice = [n for n in ch.notes if "used twice" in n]
    assert len(twice) == 1 and "A:10" in twice[0]
    assert not any("used twice" in n for n in load_chain(data_dir / "1BDD.pdb").notes)
    assert not any("used twice" in n for n in load_chain(data_dir / "1UBQ.pdb").notes)
    ion = "HETATM 9999 CA    CA A  10      10.000  10.000  10.000  1.00  0.00          CA\n"
    with_ion = tmp_path / "ion.pdb"
    with_ion.write_text("".join(lines[:-2] + [ion] + lines[-2:]))  # a calcium ion numbered 10
    assert not any("used twice" in n for n in load_chain(with_ion).notes)


def test_a_residue_range_beyond_the_chain_is_narrowed_with_a_note(data_dir):
    whole = load_chain(data_dir / "1BDD.pdb", residues="0-1000")
    assert whole.n_residues == 60
    assert [n for n in whole.notes if n.startswith("--residues")] == [
        "--residues 0-1000 reaches beyond the residues with a C-alpha: folding A:1-60"]
    inside = load_chain(data_dir / "1BDD.pdb", residues="5-50")
    assert inside.n_residues == 46 and not any(n.startswith("--residues") for n in inside.notes)
