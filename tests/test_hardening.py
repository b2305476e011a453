"""Hostile and odd inputs, numerical edge cases, downloads, reproducibility (issue 8)."""

import gzip
import io
import json
import math
import urllib.error
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from foldpath.cli import main
from foldpath.core import ChainPotential
from foldpath.core import _pairs as K
from foldpath.core import geometry as G
from foldpath.errors import FetchError
from foldpath.protein import FoldParams, fold, load_chain
from foldpath.protein import fetch as F

SHARED = Path(__file__).resolve().parents[1] / "data"  # the shipped real entries (data/SOURCES.md)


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


# ------------------------------------------------------------------ property tests


@settings(max_examples=40, deadline=None)
@given(p=st.integers(5, 40), seed=st.integers(0, 2**31 - 1))
def test_random_chain_coords_angles_coords(p, seed):
    rng = np.random.default_rng(seed)
    lengths = rng.uniform(2.8, 4.0, p - 1)
    theta = rng.uniform(0.3, math.pi - 0.05, p - 2)
    phi = rng.uniform(0, 2 * math.pi, p - 3)
    x = G.coords_from_torsions(lengths, theta, phi, pose=rng.normal(size=6))
    t2, f2 = G.torsions_from_coords(x)
    np.testing.assert_allclose(t2, theta, atol=1e-9)
    d = np.abs(f2 - phi)
    assert np.all(np.minimum(d, 2 * math.pi - d) < 1e-9)
    np.testing.assert_allclose(G.bond_lengths(x), lengths, atol=1e-9)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), k=st.sampled_from([1.0, 8.0, 512.0]))
def test_gradient_vs_finite_differences_at_random_states(seed, k):
    rng = np.random.default_rng(seed)
    p = 14
    lengths = np.full(p - 1, 3.8)
    goal = np.concatenate([rng.uniform(1.4, 2.2, p - 2), rng.uniform(0, 2 * math.pi, p - 3)])
    w = goal + rng.normal(scale=0.3, size=goal.shape)
    w[: p - 2] = np.clip(w[: p - 2], 0.5, 3.0)
    pot = ChainPotential(goal, lengths, np.full(p, 1.0))
    v = pot.evaluate(w, k)
    assume(v.min_excess > 0.5)  # overlapping: the potential is not defined there
    h = 1e-6
    fd = np.array([(pot.log_phi_hat(w + h * e, k) - pot.log_phi_hat(w - h * e, k)) / (2 * h) for e in np.eye(len(w))])
    assert np.abs(fd - v.gradient).max() <= 1e-5 * np.abs(fd).max()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_potential_invariant_under_rigid_motion(seed, ):
    rng = np.random.default_rng(seed)
    x = load_chain(Path(__file__).resolve().parents[1] / "data" / "1GB1.pdb").coords
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    y = x @ q.T + rng.normal(scale=50, size=3)
    radii = np.full(len(x), 1.5)
    f1, f2 = np.empty_like(x), np.empty_like(x)
    s1, _ = K.pair_barrier(np.ascontiguousarray(x), radii, 2, f1)
    s2, _ = K.pair_barrier(np.ascontiguousarray(y), radii, 2, f2)
    assert s1 == pytest.approx(s2, rel=1e-12)
    np.testing.assert_allclose(f1 @ q.T, f2, atol=1e-9)
    for a, b in zip(G.torsions_from_coords(x), G.torsions_from_coords(y)):
        d = np.abs(a - b)
        assert np.all(np.minimum(d, 2 * math.pi - d) < 1e-9)


# ------------------------------------------------------------------ fuzz


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_fuzz_mutated_pdb_never_tracebacks(data, tmp_path_factory, capsys):
    pid = data.draw(st.sampled_from(["1BDD", "1GB1", "1SHG"]))
    root = Path(__file__).resolve().parents[1] / "data"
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


# ------------------------------------------------------------------ numerical edge cases


def _chain_from_coords(x, name="TEST"):
    from foldpath.protein.structure import Chain, _frozen

    t, f = G.torsions_from_coords(x)
    p = len(x)
    return Chain(name, name, "A", 1, "A" * p, ("ALA",) * p, tuple(str(i + 1) for i in range(p)),
                 _frozen(x), _frozen(G.bond_lengths(x)), _frozen(t), _frozen(f))


def test_native_closer_than_two_radii_shrinks_radii_with_a_note(chains):
    ch = chains("1BDD")
    theta = ch.theta.copy()
    theta[30] = math.radians(45)  # i, i+2 only 2.9 Å apart
    x = G.local_coords(ch.lengths, theta, ch.phi)
    with pytest.warns(UserWarning, match="radius shrunk"):
        res = fold(_chain_from_coords(x), FoldParams(max_steps=2000))
    assert res.radius < 1.5 and any("shrunk" in n for n in res.notes)
    assert res.status == "converged"


def test_nearly_straight_native_segment(chains):
    ch = chains("1GB1")
    theta = ch.theta.copy()
    theta[-3:] = math.pi - 1e-3  # the C-terminal tail nearly straight (no clash)
    x = G.local_coords(ch.lengths, theta, ch.phi)
    from foldpath.protein.structure import closest_nonbonded

    assert closest_nonbonded(x) > 3.0
    res = fold(_chain_from_coords(x))
    assert res.status == "converged" and res.final_rmsd < 0.5 and np.isfinite(res.run.series["gamma"]).all()


def test_start_that_cannot_move_is_stuck(chains):
    ch = chains("1BDD")
    w = ch.torsions.copy()
    w[: ch.n_residues - 2] = math.radians(30)  # i, i+2 overlap everywhere
    res = fold(ch, FoldParams(), start=w)
    assert res.status == "stuck" and res.steps == 0 and any("overlaps" in n for n in res.notes)


def test_non_finite_numbers_stop_with_a_status(chains):
    from foldpath.core import run_chain

    ch = chains("1BDD")
    goal = ch.torsions.copy()
    goal[5] = 1e200  # γ overflows to inf
    run = run_chain(ch.torsions, goal, ch.lengths, np.full(ch.n_residues, 1.5))
    assert run.status == "numerical_error"
    with pytest.raises(ValueError):
        run_chain(np.full_like(goal, np.nan), ch.torsions, ch.lengths, np.full(ch.n_residues, 1.5))


# ------------------------------------------------------------------ downloads


class _Resp(io.BytesIO):
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def test_download_validated_https_atomic_capped(tmp_path, monkeypatch, data_dir):
    monkeypatch.setenv("FOLDPATH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("FOLDPATH_OFFLINE", raising=False)
    calls = []
    body = (data_dir / "1UBQ.pdb").read_bytes()

    def fake(req, timeout):
        calls.append((req.full_url, timeout))
        return _Resp(body)

    monkeypatch.setattr(F.urllib.request, "urlopen", fake)
    from foldpath.errors import FoldpathError

    with pytest.raises(FoldpathError, match="file not found"):
        F.resolve("no/such/1abc.pdb")  # not a file, not an ID: no download attempted
    with pytest.raises(FetchError):
        F.download("ABCD")  # IDs start with a digit
    assert calls == []
    path = F.resolve("9UBQ")
    assert calls[0][0] == "https://files.rcsb.org/download/9UBQ.pdb" and calls[0][1] == F.TIMEOUT
    assert path == tmp_path / "cache" / "9UBQ.pdb" and path.read_bytes() == body
    assert not list((tmp_path / "cache").glob("*.part"))
    assert F.resolve("9UBQ") == path and len(calls) == 1  # the cache answers next time
    monkeypatch.setattr(F, "MAX_BYTES", 100)
    with pytest.raises(FetchError, match="larger"):
        F.download("8UBQ")
    assert not (tmp_path / "cache" / "8UBQ.pdb").exists()
    assert not list((tmp_path / "cache").glob("*.part"))


def test_download_offline_and_missing(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("FOLDPATH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("FOLDPATH_OFFLINE", raising=False)

    def offline(req, timeout):
        raise urllib.error.URLError("Name or service not known")

    monkeypatch.setattr(F.urllib.request, "urlopen", offline)
    code = main(["fold", "7ABC", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "offline" in err and len(err.strip().splitlines()) == 1

    def missing(req, timeout):
        raise urllib.error.HTTPError(req.full_url, 404, "Not Found", {}, None)

    monkeypatch.setattr(F.urllib.request, "urlopen", missing)
    with pytest.raises(FetchError, match="404"):
        F.download("7ABC")
    assert not (tmp_path / "cache").exists() or not list((tmp_path / "cache").iterdir())


# ------------------------------------------------------------------ reproducibility


def test_fold_outputs_reproduce_byte_for_byte(tmp_path, data_dir):
    for n in (1, 2):
        assert main(["fold", str(data_dir / "1BF4.pdb"), "--out", str(tmp_path / f"r{n}"), "--quiet", "--seed", "3"]) == 0
    for f in ("contacts.csv", "series.csv", "formation_table.csv", "trajectory.pdb"):
        assert (tmp_path / "r1" / f).read_bytes() == (tmp_path / "r2" / f).read_bytes()
    a, b = (json.loads((tmp_path / f"r{n}" / "summary.json").read_text()) for n in (1, 2))
    a.pop("run_seconds"), b.pop("run_seconds")
    a.pop("source"), b.pop("source")
    assert a == b
    assert a["parameters"]["seed"] == 3 and a["versions"]["numba"]
