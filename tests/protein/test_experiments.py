"""Agreement with experiment: the file format, the unit times and the score."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from foldpath.cli import main
from foldpath.errors import ParameterError
from foldpath.protein.experiments import Unit, agreement, read_experiments, unit_contacts, unit_times

HEAD = "pdb,chain,unit,residues,stage,evidence,source\n"


def test_score_on_a_hand_built_case():
    units = [Unit("X", "A", "e1", ((), ()), "early"), Unit("X", "A", "l1", ((), ()), "late"),
             Unit("X", "A", "l2", ((), ()), "late"), Unit("X", "A", "l3", ((), ()), "late"),
             Unit("X", "A", "none", ((), ()), "late")]
    times = {"e1": (10.0, 3), "l1": (20.0, 2), "l2": (5.0, 1), "l3": (10.0, 4), "none": (math.nan, 0)}
    # (e1, l1) right, (e1, l2) wrong, (e1, l3) a tie (one half); the unit without contacts is out
    assert agreement(units, times) == (pytest.approx(1.5 / 3), 3)
    assert math.isnan(agreement(units[:1], times)[0])


def test_unit_contacts_inside_and_between_ranges():
    ids = tuple(str(n) for n in range(1, 21))
    contacts = np.array([[0, 4], [1, 14], [10, 14], [2, 3], [12, 18]])
    inside = Unit("X", "A", "u", (((1, ""), (5, "")),), "early")
    between = Unit("X", "A", "v", (((1, ""), (5, "")), ((11, ""), (15, ""))), "late")
    assert unit_contacts(ids, contacts, inside).tolist() == [0, 3]
    assert unit_contacts(ids, contacts, between).tolist() == [1]
    first = np.array([7, 30, -1, 9, 2])
    t = unit_times(ids, contacts, first, [inside, between])
    assert t == {"u": (8.0, 2), "v": (30.0, 1)}


def test_unit_ranges_run_in_file_order_where_numbers_do_not_rise():
    """A chain numbered 4A–12A before 1–10 (a pro-domain, as 1AYE's 4A–99A before 1–309): the
    range 1-5 is the five residues numbered 1 to 5, not also 4A and 5A, whose (number, code)
    keys lie between 1 and 5 as well."""
    ids = tuple([f"{n}A" for n in range(4, 13)] + [str(n) for n in range(1, 11)])
    contacts = np.array([[9, 13], [0, 1], [0, 10]])  # 1–5; 4A–5A; 4A–2
    unit = Unit("X", "A", "u", (((1, ""), (5, "")),), "early")
    assert unit_contacts(ids, contacts, unit).tolist() == [0]
    between = Unit("X", "A", "v", (((4, "A"), (5, "A")), ((1, ""), (3, ""))), "late")
    assert unit_contacts(ids, contacts, between).tolist() == [2]


def test_ranges_and_bad_rows(tmp_path):
    f = tmp_path / "e.csv"
    f.write_text("# comment\n" + HEAD + "1ABC,A,h,52A-60;70-75,early,phi,someone\n")
    (u,) = read_experiments(f)
    assert u.ranges == (((52, "A"), (60, "")), ((70, ""), (75, "")))
    bad = {
        "1ABC,A,h,60-52,early,phi,x\n": "ends before it starts",
        "1ABC,A,h,1-5;6-9;10-12,early,phi,x\n": "one range",
        "1ABC,A,h,1-5,soon,phi,x\n": "stage must be early or late",
        "1ABC,A,h,five,early,phi,x\n": "residues 'five'",
        ",A,h,1-5,early,phi,x\n": "must not be empty",
    }
    for row, msg in bad.items():
        f.write_text(HEAD + row)
        with pytest.raises(ParameterError, match=msg) as e:
            read_experiments(f)
        assert "line 2" in str(e.value)
    f.write_text("pdb,unit,stage\n1ABC,h,early\n")
    with pytest.raises(ParameterError, match="missing column"):
        read_experiments(f)


@pytest.mark.integration
def test_compare_scores_a_user_file_for_an_unshipped_protein(tmp_path, data_dir, capsys):
    """Any file in the format works: here a protein given by path, unknown to Table 4.5."""
    prot = tmp_path / "myprotein.pdb"
    prot.write_text("".join(l for l in (data_dir / "1GB1.pdb").read_text().splitlines(True)
                            if l.startswith(("ATOM", "HELIX", "SHEET", "TER", "END"))))
    exp = tmp_path / "mine.csv"
    exp.write_text(HEAD + f"{prot},A,hairpin2,42-46;51-55,early,phi,x\n"
                          f"{prot},A,hairpin1,2-8;13-19,late,phi,x\n")
    code = main(["compare", "--experiments", str(exp), "--out", str(tmp_path / "c"), "--quiet"])
    assert code == 0
    (row,) = list(csv.DictReader(open(tmp_path / "c" / "compare.csv")))
    assert row["exp_pairs"] == "1" and float(row["exp_score"]) in (0.0, 0.5, 1.0)
    # the score is the path's own order of the two hairpins
    times = dict(part.split("=") for part in row["exp_units"].split(", "))
    t2, t1 = (float(times[k].split(":")[1]) for k in ("hairpin2", "hairpin1"))
    assert float(row["exp_score"]) == (1.0 if t2 < t1 else 0.0 if t2 > t1 else 0.5)


def _shipped(data_dir):
    """{ID: file} of the shipped structures (PDB format or mmCIF)."""
    return {p.stem: p for p in sorted(data_dir.glob("*.cif")) + sorted(data_dir.glob("*.pdb"))}


def test_shipped_experiments_file_reads_and_names_shipped_structures(data_dir):
    units = read_experiments(data_dir / "experiments.csv")
    # an ID, or a shipped file's name (an extract: 1DIV_CTL9.pdb)
    assert units and {Path(u.pdb).stem for u in units} <= set(_shipped(data_dir))
    assert {u.stage for u in units} == {"early", "late"}
    # every row says whether it was checked against the paper (an extra column the reader ignores)
    with open(data_dir / "experiments.csv") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    assert len(rows) == len(units)
    assert {r["checked"] for r in rows} <= {"abstract", "full", "unchecked"}
    assert all(r["checked"] in ("abstract", "full") for r in rows if r["pdb"] == "1FKI")


def test_an_extra_column_is_ignored(tmp_path):
    f = tmp_path / "e.csv"
    f.write_text("pdb,chain,unit,residues,stage,evidence,source,checked\n"
                 "1ABC,A,h,1-5;8-12,early,phi,\"A, B & C, J. 1 (2000) 1\",abstract\n")
    (u,) = read_experiments(f)
    assert (u.pdb, u.name, u.stage, u.source) == ("1ABC", "h", "early", "A, B & C, J. 1 (2000) 1")
    assert u.ranges == (((1, ""), (5, "")), ((8, ""), (12, "")))


def test_every_shipped_unit_covers_native_contacts(data_dir, chains):
    """Each row's ranges map onto residues of its file that make native contacts (C-alpha < 7 Å,
    ≥ 3 apart), found here from the coordinates with a plain loop."""
    from foldpath.protein import load_chain

    files = _shipped(data_dir)
    for u in read_experiments(data_dir / "experiments.csv"):
        stem = Path(u.pdb).stem
        pdb_format = files[stem].suffix == ".pdb"
        ch = chains(stem) if u.chain in ("", "A") and pdb_format else load_chain(files[stem], chain=u.chain or None)
        nums = [int("".join(c for c in r if c.isdigit() or c == "-")) for r in ch.residue_ids]
        x = ch.coords
        (a0, a1), *rest = [(lo[0], hi[0]) for lo, hi in u.ranges]
        b0, b1 = rest[0] if rest else (a0, a1)
        n = sum(1 for i in range(len(x)) for j in range(i + 3, len(x))
                if np.linalg.norm(x[i] - x[j]) < 7.0
                and ((a0 <= nums[i] <= a1 and b0 <= nums[j] <= b1)
                     or (b0 <= nums[i] <= b1 and a0 <= nums[j] <= a1)))
        assert n > 0, (u.pdb, u.name)


def test_profile_matches_a_replay_of_the_stored_frames(chains, tmp_path):
    """Recompute first formation, Q(t) and the Q = 0.5 snapshot from the written frames alone."""
    import foldpath
    from pathcheck import read_models

    path = foldpath.fold(chains("1UBQ"))
    folder = path.save(tmp_path / "u")
    frames = np.array(read_models(folder / "trajectory.pdb"))  # every step, superposed
    con = path.contacts()
    i, j = con["i"].to_numpy() - 1, con["j"].to_numpy() - 1
    d = np.linalg.norm(frames[:, i] - frames[:, j], axis=2)  # (frames, contacts)
    formed = d < 7.0
    first = np.where(formed.any(axis=0), formed.argmax(axis=0), -1)
    q = formed.mean(axis=1)
    t_star = int(np.flatnonzero(q >= 0.5)[0])
    p = len(frames[0])
    ok = (first >= 0) & (first <= t_star)
    want = np.full(p, np.nan)
    for r in range(p):
        mine = (i == r) | (j == r)
        if mine.any():
            want[r] = ok[mine].mean()
    prof = path.profile()
    # the PDB's 3 decimals can move a contact at exactly 7 Å by a step: allow a few residues
    diff = np.abs(np.nan_to_num(prof["fraction"].to_numpy() - want))
    assert (diff > 1e-5).sum() <= 3 and np.isnan(prof["fraction"].to_numpy()).sum() == np.isnan(want).sum()


def test_phi_correlation(chains, tmp_path):
    import foldpath

    path = foldpath.fold(chains("1GB1"))
    prof = path.profile().dropna()
    f = tmp_path / "phi.csv"
    f.write_text("residue,phi\n" + "".join(f"{r},{v}\n" for r, v in zip(prof["residue"], prof["fraction"])))
    c = path.phi_correlation(f)
    assert c["n"] == len(prof) and c["spearman"] == pytest.approx(1.0) and c["pearson"] == pytest.approx(1.0)
    f.write_text("res,phi\n1,0.5\n")
    with pytest.raises(ParameterError, match="columns residue and phi"):
        path.phi_correlation(f)


@pytest.mark.integration
def test_fold_phi_option(data_dir, tmp_path, capsys):
    phi = tmp_path / "phi.csv"
    phi.write_text("residue,phi\n" + "".join(f"{r},{(r % 5) / 5}\n" for r in range(1, 61)))
    assert main(["fold", str(data_dir / "1BDD.pdb"), "--out", str(tmp_path / "a"), "--phi", str(phi)]) == 0
    out = capsys.readouterr().out
    import json

    c = json.loads((tmp_path / "a" / "phi_correlation.json").read_text())
    assert c["n"] > 40 and f"Spearman {c['spearman']:+.2f}" in out
    phi.write_text("residue;phi\n")
    assert main(["fold", str(data_dir / "1BDD.pdb"), "--out", str(tmp_path / "b"), "--phi", str(phi)]) == 2
    assert not (tmp_path / "b").exists()


def test_bootstrap_interval_against_a_slow_loop_and_pooled_weights():
    from foldpath.protein.experiments import bootstrap_interval, pooled_interval

    assert bootstrap_interval([0.5] * 7) == (0.5, 0.5)
    assert all(math.isnan(v) for v in bootstrap_interval([math.nan]))
    v = np.array([0.0, 1.0] * 50)
    lo, hi = bootstrap_interval(v, n_boot=4000, seed=3)
    # the same percentile bootstrap, resampled one draw at a time
    rng = np.random.default_rng(3)
    idx = rng.integers(0, len(v), size=(4000, len(v)))
    means = sorted(sum(v[k] for k in row) / len(v) for row in idx)
    assert lo == pytest.approx(np.quantile(means, 0.025)) and hi == pytest.approx(np.quantile(means, 0.975))
    assert 0.38 < lo < 0.45 and 0.55 < hi < 0.62  # ±1.96 · 0.05 around 0.5
    # two proteins: all right with 1 pair, all wrong with 3 pairs → pooled 1/4, no spread
    assert pooled_interval([(np.ones(5), 1), (np.zeros(4), 3)]) == (0.25, 0.25, 0.25)
    point, lo, hi = pooled_interval([(v, 2), (np.ones(10), 2)])
    assert point == pytest.approx(0.75) and lo < 0.75 < hi


@pytest.mark.integration
def test_batch_records_each_starts_contacts_and_the_profile_over_starts(chains, tmp_path):
    """starts.csv's first_steps equal a fold of the same start made apart from the batch; the
    batch's profile.csv is their mean profile, recomputed here by a plain loop."""
    import pandas as pd

    import foldpath
    from foldpath.protein.fold import FoldParams, fold
    from foldpath.protein.starts import perturbed_start, start_pool

    ch = chains("1BDD")
    res = foldpath.batch(ch, starts=4, seed=2, out=tmp_path / "b")
    df = res.starts
    ref = fold(ch, FoldParams(frame_stride=1))
    pool = start_pool(ref.run.frames, ref.run.frame_steps, ref.run.steps, 0.4)
    i, j = ref.contacts[:, 0], ref.contacts[:, 1]
    per_start = []
    for _, r in df[df["status"] == "converged"].iterrows():
        st = perturbed_start(pool, ch.torsions, ch.lengths, 1.5, 4 * math.pi, 2, int(r["start"]),
                             FoldParams().beta_separation)  # the batch's clash rule
        alone = foldpath.fold(ch, start=st.w, seed=st.seed)
        first = np.array(r["first_steps"].split(), dtype=int)
        q = alone.series()["Q"].to_numpy()
        assert first.tolist() == alone.contacts()["first_step"].fillna(-1).astype(int).tolist()
        assert int(r["q50_step"]) == int(np.flatnonzero(q >= 0.5)[0])
        frac = []
        for b in range(ch.n_residues):
            mine = (i == b) | (j == b)
            ok = (first[mine] >= 0) & (first[mine] <= int(r["q50_step"]))
            frac.append(ok.mean() if mine.any() else np.nan)
        per_start.append(frac)
    assert len(per_start) >= 3
    with pytest.warns(RuntimeWarning):  # residues without contacts: NaN in every start
        want = np.nanmean(np.array(per_start, dtype=float), axis=0)
    got = pd.read_csv(tmp_path / "b" / "profile.csv", comment="#")
    assert np.allclose(got["fraction"].to_numpy(), want, atol=1e-6, equal_nan=True)
    assert (got["n_starts"] == len(per_start)).all()
    assert res.profile()["fraction"].to_numpy() == pytest.approx(got["fraction"].to_numpy(), nan_ok=True)


@pytest.mark.integration
def test_compare_over_starts_prints_scores_with_intervals(data_dir, tmp_path, capsys):
    f = tmp_path / "e.csv"
    f.write_text(HEAD + "1BDD,A,helix2,25-37,early,phi,x\n1BDD,A,helix1,10-19,late,phi,x\n"
                 "1BDD,A,helix3,41-55,late,phi,x\n")
    out = tmp_path / "c"
    assert main(["compare", "--experiments", str(f), "--starts", "4", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Exp. over starts [95 % CI]" in text and "Over perturbed starts:" in text
    with open(out / "compare.csv") as fh:
        row = next(csv.DictReader(fh))
    over = [l for l in text.splitlines() if l.startswith("Over perturbed starts:")][0]
    assert (f"local-first {float(row['exp_local']):.2f}" in over
            and f"size-first {float(row['exp_size']):.2f}" in over)  # the baselines beside the CI
    # recompute each start's score from the recorded first_steps with the plain definitions
    import pandas as pd

    df = pd.read_csv(out / "1BDD-batch" / "starts.csv", dtype={"first_steps": str})
    from foldpath.protein import load_chain

    ch = load_chain(data_dir / "1BDD.pdb")
    d = np.linalg.norm(ch.coords[:, None] - ch.coords[None], axis=2)
    contacts = [(a, b) for a in range(len(d)) for b in range(a + 3, len(d)) if d[a, b] < 7.0]
    ids = [int(r) for r in ch.residue_ids]
    scores = []
    for _, r in df[df["status"] == "converged"].iterrows():
        first = np.array(r["first_steps"].split(), dtype=int)
        t = {}
        for name, (a, b) in {"helix2": (25, 37), "helix1": (10, 19), "helix3": (41, 55)}.items():
            sel = [k for k, (x, y) in enumerate(contacts) if a <= ids[x] <= b and a <= ids[y] <= b]
            t[name] = first[sel][first[sel] >= 0].mean()
        s = [1.0 if t["helix2"] < t[lt] else 0.5 if t["helix2"] == t[lt] else 0.0 for lt in ("helix1", "helix3")]
        scores.append(sum(s) / 2)
    assert int(row["exp_starts"]) == len(scores)
    fwd = df[df["status"] == "converged"]["route"].eq("forward").sum()  # 1BDD folds forward
    assert int(row["exp_starts_forward"]) == fwd == len(scores)
    assert float(row["exp_score_starts"]) == pytest.approx(np.mean(scores), abs=1e-4)
    assert float(row["exp_ci_low"]) <= float(row["exp_score_starts"]) <= float(row["exp_ci_high"])


def test_baselines_against_a_plain_loop():
    """local-first and size-first unit times, and their scores, by hand and by a plain loop."""
    from foldpath.protein.experiments import baseline_times, same_pairs

    ids = tuple(str(n) for n in range(1, 31))
    contacts = np.array([[0, 4], [1, 5], [2, 6], [10, 22], [11, 21], [12, 20], [13, 19], [25, 29]])
    units = [Unit("X", "A", "helix", (((1, ""), (7, "")),), "early"),
             Unit("X", "A", "hairpin", (((11, ""), (14, "")), ((20, ""), (23, ""))), "late"),
             Unit("X", "A", "tail", (((26, ""), (30, "")),), "late"),
             Unit("X", "A", "empty", (((8, ""), (9, "")),), "late")]
    local = baseline_times(ids, contacts, units, "local")
    size = baseline_times(ids, contacts, units, "size")
    assert local["helix"] == (4.0, 3) and local["hairpin"] == ((12 + 10 + 8 + 6) / 4, 4)
    assert local["tail"] == (4.0, 1) and math.isnan(local["empty"][0])
    assert size["helix"] == (-3.0, 3) and size["hairpin"] == (-4.0, 4) and size["tail"] == (-1.0, 1)
    # helix vs hairpin: local right (4 < 9), size wrong (3 < 4 contacts); helix vs tail: local a
    # tie, size right
    assert agreement(units, local) == (pytest.approx(1.5 / 2), 2)
    assert agreement(units, size) == (pytest.approx(1 / 2), 2)
    for kind, times in (("local", local), ("size", size)):  # a plain loop over the contacts
        for u in units:
            mine = [(i, j) for i, j in contacts
                    if (len(u.ranges) == 1 and all(u.ranges[0][0][0] <= int(ids[x]) <= u.ranges[0][1][0] for x in (i, j)))
                    or (len(u.ranges) == 2 and any(
                        u.ranges[0][0][0] <= int(ids[a]) <= u.ranges[0][1][0]
                        and u.ranges[1][0][0] <= int(ids[b]) <= u.ranges[1][1][0] for a, b in ((i, j), (j, i))))]
            want = (sum(abs(j - i) for i, j in mine) / len(mine) if kind == "local" else -len(mine)) if mine else math.nan
            assert times[u.name][0] == pytest.approx(want, nan_ok=True)
    # scored on the path's pairs: a unit the path never formed is left out of the baseline too
    path = {"helix": (5.0, 3), "hairpin": (math.nan, 4), "tail": (9.0, 1), "empty": (math.nan, 0)}
    assert agreement(units, same_pairs(size, path)) == (1.0, 1)


def test_burial_baseline_by_hand_and_by_a_plain_loop():
    """burial-first: minus the mean native-contact count of the unit's residues, each residue's
    count taken over the whole chain's contacts."""
    from foldpath.protein.experiments import baseline_times

    ids = tuple(str(n) for n in range(1, 31))
    # residue 4 (index 3) is a hub: contacts with 0, 7, 8, 20 and 21 besides the helix's own
    contacts = np.array([[0, 3], [0, 4], [1, 5], [3, 7], [3, 8], [3, 20], [3, 21], [10, 22],
                         [11, 21], [25, 29]])
    units = [Unit("X", "A", "helix", (((1, ""), (6, "")),), "early"),
             Unit("X", "A", "hairpin", (((11, ""), (12, "")), ((22, ""), (23, ""))), "late"),
             Unit("X", "A", "tail", (((26, ""), (30, "")),), "late"),
             Unit("X", "A", "empty", (((14, ""), (16, "")),), "late")]
    burial = baseline_times(ids, contacts, units, "burial")
    # helix: contacts (0,3), (0,4), (1,5); residues 0, 1, 3, 4, 5 with 2, 1, 5, 1, 1 contacts
    assert burial["helix"] == (pytest.approx(-10 / 5), 3)
    # hairpin: (10,22), (11,21); residues 10, 11, 21, 22 with 1, 1, 2, 1
    assert burial["hairpin"] == (pytest.approx(-5 / 4), 2)
    assert burial["tail"] == (pytest.approx(-1.0), 1) and math.isnan(burial["empty"][0])
    assert agreement(units, burial) == (1.0, 2)  # the helix holds the hub: it comes first
    count = {}
    for i, j in contacts:  # a plain loop: every residue's contacts, then the unit's mean
        count[i] = count.get(i, 0) + 1
        count[j] = count.get(j, 0) + 1
    for u in units[:3]:
        lo, hi = u.ranges[0][0][0], u.ranges[0][1][0]
        if len(u.ranges) == 1:
            mine = [(i, j) for i, j in contacts if lo <= i + 1 <= hi and lo <= j + 1 <= hi]
        else:
            lo2, hi2 = u.ranges[1][0][0], u.ranges[1][1][0]
            mine = [(i, j) for i, j in contacts if lo <= i + 1 <= hi and lo2 <= j + 1 <= hi2]
        residues = sorted({r for c in mine for r in c})
        assert burial[u.name][0] == pytest.approx(-sum(count[r] for r in residues) / len(residues))


def test_energy_baseline_by_hand_from_the_shipped_table(data_dir):
    """energy-first: minus the mean −e_ij of the unit's native contacts, e_ij read here straight
    from data/contact_energies_mj1996.csv (a plain csv parse, not the package's reader)."""
    from foldpath.protein.experiments import baseline_times

    rows = [r for r in csv.reader(open(data_dir / "contact_energies_mj1996.csv"))
            if r and not r[0].startswith("#")]
    names = rows[0][1:]
    e = {(a[0], b): float(v) for a in rows[1:] for b, v in zip(names, a[1:])}
    ids = tuple(str(n) for n in range(1, 13))
    res = ["LEU", "ILE", "LYS", "GLU", "LEU", "PHE", "LYS", "LYS", "GLU", "ASP", "LYS", "GLU"]
    # a hydrophobic pair of contacts in 1-6 (few), three charged ones in 7-12 (more)
    contacts = np.array([[0, 4], [1, 5], [6, 9], [6, 10], [7, 11]])
    units = [Unit("X", "A", "core", (((1, ""), (6, "")),), "early"),
             Unit("X", "A", "surface", (((7, ""), (12, "")),), "late")]
    t = baseline_times(ids, contacts, units, "energy", res)
    assert t["core"] == (pytest.approx(-(-e["LEU", "LEU"] - e["ILE", "PHE"]) / 2), 2)
    assert t["surface"] == (pytest.approx(-(-e["LYS", "ASP"] - e["LYS", "LYS"] - e["LYS", "GLU"]) / 3), 3)
    assert agreement(units, t) == (1.0, 1)  # stronger contacts first, though fewer
    assert agreement(units, baseline_times(ids, contacts, units, "size")) == (0.0, 1)
    with pytest.raises(ValueError, match="residue names"):
        baseline_times(ids, contacts, units, "energy")


@pytest.mark.integration
def test_compare_prints_and_writes_the_baselines(tmp_path, data_dir, capsys):
    exp = tmp_path / "e.csv"
    exp.write_text(HEAD + "1GB1,A,hairpin2,42-46;51-55,early,phi,x\n"
                          "1GB1,A,hairpin1,2-8;13-19,late,phi,x\n"
                          "1GB1,A,helix,23-36,late,phi,x\n")
    assert main(["compare", "--experiments", str(exp), "--out", str(tmp_path / "c")]) == 0
    out = capsys.readouterr().out
    (row,) = list(csv.DictReader(open(tmp_path / "c" / "compare.csv")))
    from foldpath.protein import load_chain
    from foldpath.protein.contacts import native_contacts
    from foldpath.protein.experiments import baseline_times

    ch = load_chain(data_dir / "1GB1.pdb")
    units = read_experiments(exp)
    c = native_contacts(ch.coords, 7.0, 3)
    for col, kind in (("exp_local", "local"), ("exp_size", "size"), ("exp_burial", "burial"),
                      ("exp_energy", "energy"), ("exp_segments", "segments")):
        want = agreement(units, baseline_times(ch.residue_ids, c, units, kind,
                                               ch.residue_names, ch.heavy_atom_counts(c)))[0]
        assert float(row[col]) == pytest.approx(want, abs=1e-4)
    assert row["exp_pairs"] == "2" and row["route"] == "forward"
    line = [l for l in out.splitlines() if l.startswith("Agreement with experiment")][0]
    assert f"local-first {float(row['exp_local']):.2f}" in line and f"size-first {float(row['exp_size']):.2f}" in line
    assert f"burial-first {float(row['exp_burial']):.2f}" in line and "chance 0.50" in line
    assert f"energy-first {float(row['exp_energy']):.2f}" in line
    assert f"two-segment {float(row['exp_segments']):.2f}" in line


def test_phi_correlation_reports_the_contact_count_baseline(chains, tmp_path):
    import foldpath
    from scipy import stats

    path = foldpath.fold(chains("1GB1"))
    prof = path.profile().dropna()
    f = tmp_path / "phi.csv"
    phi = (prof["n_contacts"] % 7) / 7.0  # any numbers: the baseline is their rank correlation with counts
    f.write_text("residue,phi\n" + "".join(f"{r},{v}\n" for r, v in zip(prof["residue"], phi)))
    c = path.phi_correlation(f)
    assert c["contact_count_spearman"] == pytest.approx(stats.spearmanr(prof["n_contacts"], phi)[0])
    # the two-segment model's Φ: its residues' native probability at the top, from the chain
    from foldpath.protein.contacts import native_contacts
    from foldpath.protein.energetics import contact_energies
    from foldpath.protein.segments import segment_model

    ch = chains("1GB1")
    nc = native_contacts(ch.coords, 7.0, 3)
    native = segment_model(ch.n_residues, nc, contact_energies(ch.residue_names, nc),
                           at_top=True).residues
    rows = [ch.residue_ids.index(r) for r in prof["residue"]]
    assert c["segments_spearman"] == pytest.approx(stats.spearmanr(native[rows], phi)[0])
    again = foldpath.read(path.save(tmp_path / "out")).phi_correlation(f)  # from the files alone
    assert again["segments_spearman"] == pytest.approx(c["segments_spearman"])


def test_a_unit_named_twice_for_one_protein_is_refused_with_both_lines(tmp_path):
    """Units are timed by name: the second row would silently replace the first's residues."""
    f = tmp_path / "exp.csv"
    f.write_text("pdb,chain,unit,residues,stage,evidence,source\n"
                 "1BDD,,a1,10-19,early,,\n1BDD,,a3,42-55,late,,\n# a comment\n"
                 "1BDD,,a1,25-37,late,,\n")
    with pytest.raises(ParameterError, match=r"line 5: unit a1 of 1BDD is named on line 2 too"):
        read_experiments(f)
    f.write_text("pdb,chain,unit,residues,stage,evidence,source\n"
                 "1BDD,A,a1,10-19,early,,\n1GB1,,a1,1-8,late,,\n1BDD,B,a1,1-8,late,,\n")
    assert len(read_experiments(f)) == 3  # the same name on other proteins or chains is fine
    f.write_text("pdb,chain,unit,residues,stage,evidence,source\n"
                 "1BDD,A,a1,10-19,early,,\n1BDD,,a1,1-8,late,,\n")
    with pytest.raises(ParameterError, match="named on line 2 too"):  # no chain: chain A too
        read_experiments(f)


def _phi_values(path):
    """{residue number: Φ clipped to [0, 1]} of a Φ file's usable rows, by a plain reading: the
    rows marked reliable where the file has that column, else Φ within [−0.5, 1.5]."""
    with open(path) as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    out = {}
    for r in rows:
        v = float(r["phi"])
        if ("reliable" in r and r["reliable"] == "1") or ("reliable" not in r and -0.5 <= v <= 1.5):
            out[int(r["residue"])] = min(max(v, 0.0), 1.0)
    return out


def test_rows_read_from_phi_follow_their_rule(data_dir):
    """data/experiments_phi.csv (benchmarks/rows_from_phi.py): every row's mean Φ, recomputed
    from its Φ file, is the one its source states; each protein's early units lie above its
    late ones by at least twice the rule's margin (0.05 either side of the protein's mean)."""
    import re

    units = read_experiments(data_dir / "experiments_phi.csv")
    assert {u.pdb for u in units} == {p.stem for p in (data_dir / "phi").glob("*.csv")}
    by_pdb = {}
    for u in units:
        phi = _phi_values(data_dir / "phi" / f"{u.pdb}.csv")
        nums = {n for lo, hi in u.ranges for n in range(lo[0], hi[0] + 1)}
        vals = [phi[n] for n in sorted(nums) if n in phi]
        stated = re.search(r"mean Φ ([0-9.]+) over (\d+) residues", u.source)
        assert stated and int(stated.group(2)) == len(vals) >= 2, u.name
        assert float(stated.group(1)) == pytest.approx(np.mean(vals), abs=0.005 + 1e-9), u.name
        by_pdb.setdefault(u.pdb, []).append((u.stage, np.mean(vals)))
    for pdb, staged in by_pdb.items():
        early = [f for s, f in staged if s == "early"]
        late = [f for s, f in staged if s == "late"]
        assert early and late, pdb  # a protein's rows are scored only in (early, late) pairs
        assert min(early) - max(late) >= 0.1 - 1e-9, pdb


def test_shipped_files_are_found_from_any_folder(tmp_path, monkeypatch, data_dir):
    """``data/experiments.csv`` and ``data/phi/ID.csv`` as the README names them work outside the
    repository (the shipped copies); a file of that name in the current folder comes first; a
    name that is shipped nowhere is still refused, naming what was given."""
    from foldpath.api import read_phi

    monkeypatch.chdir(tmp_path)
    assert len(read_experiments("data/experiments.csv")) == len(read_experiments(data_dir / "experiments.csv"))
    assert list(read_phi("data/phi/1AYI.csv")["residue"]) == list(read_phi(data_dir / "phi" / "1AYI.csv")["residue"])
    from foldpath.protein import resolve

    assert resolve("data/1AYI.pdb").read_bytes() == (data_dir / "1AYI.pdb").read_bytes()
    with pytest.raises(ParameterError, match="no such experiments file"):
        read_experiments("data/phi/../experiments.csv")  # no way out of the shipped folder
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "experiments.csv").write_text(HEAD + "1GB1,A,h,42-46;51-55,early,phi,x\n")
    assert [u.name for u in read_experiments("data/experiments.csv")] == ["h"]
    with pytest.raises(ParameterError, match="no such experiments file") as e:
        read_experiments("data/nope.csv")
    assert "data/nope.csv" in str(e.value)
    # a data folder of the user's own: a name missing there is not replaced by the shipped file
    with pytest.raises(ParameterError, match="no such experiments file"):
        read_experiments("data/experiments_phi.csv")


def test_a_structure_path_is_read_beside_the_experiments_file(tmp_path, monkeypatch, data_dir):
    """A relative path in the pdb column that is not found from the current folder is taken from
    the experiments file's folder, and compare folds and scores it from anywhere; an ID stays
    an ID."""
    import shutil

    sub = tmp_path / "study"
    (sub / "structures").mkdir(parents=True)
    shutil.copy(data_dir / "1E0L.pdb", sub / "structures" / "fbp28.pdb")
    (sub / "exp.csv").write_text(HEAD + "structures/fbp28.pdb,A,h1,8-12;18-22,early,phi,x\n"
                                 "structures/fbp28.pdb,A,h2,18-22;27-29,late,phi,x\n"
                                 "1GB1,A,h,42-46;51-55,early,phi,x\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    units = read_experiments(sub / "exp.csv")
    assert [u.pdb for u in units] == [str(sub / "structures" / "fbp28.pdb")] * 2 + ["1GB1"]
    monkeypatch.chdir(sub)  # found from here: kept as written
    assert read_experiments("exp.csv")[0].pdb == "structures/fbp28.pdb"
    monkeypatch.chdir(elsewhere)
    # the table named by a relative path, the structure by an absolute one: the same file
    assert main(["compare", "--experiments", "../study/exp.csv", str(sub / "structures" / "fbp28.pdb"),
                 "--out", str(tmp_path / "cmp"), "--quiet"]) == 0
    with open(tmp_path / "cmp" / "compare.csv") as fh:
        (row,) = list(csv.DictReader(fh))
    assert int(row["exp_pairs"]) == 1


def test_the_phi_derived_file_is_what_its_script_writes(data_dir):
    """data/experiments_phi.csv is exactly `python benchmarks/rows_from_phi.py --csv`: no row
    edited, dropped or added by hand, and the rule re-run on today's Φ files gives the same."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "benchmarks" / "rows_from_phi.py"
    out = subprocess.run([sys.executable, str(script), "--csv"], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert out == (data_dir / "experiments_phi.csv").read_text()


@pytest.mark.integration
def test_two_files_of_one_entry_get_rows_and_batches_of_their_own(tmp_path, data_dir):
    """Two files with the same HEADER ID (an entry and a renamed copy: a domain extract is such a
    pair) and two chains of one file: compare with starts names each row by what tells it apart
    (the file's own name, then the chain) and runs each batch in a folder of its own, where one
    folder would have refused the second batch."""
    import shutil

    shutil.copy(data_dir / "1E0L.pdb", tmp_path / "fbp28.pdb")
    same = f"{data_dir / '1E0L.pdb'}"
    exp = tmp_path / "exp.csv"
    exp.write_text(HEAD + "".join(f"{f},A,h1,8-12;18-22,early,phi,x\n{f},A,h2,18-22;27-29,late,phi,x\n"
                                  for f in (same, tmp_path / "fbp28.pdb")))
    out = tmp_path / "cmp"
    assert main(["compare", "--experiments", str(exp), "--starts", "2", "--out", str(out),
                 "--quiet"]) == 0
    with open(out / "compare.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["pdb"] for r in rows] == ["1E0L", "fbp28"]
    assert all(int(r["exp_pairs"]) == 1 and int(r["exp_starts"]) >= 1 for r in rows)
    assert (out / "1E0L-batch" / "starts.csv").is_file() and (out / "fbp28-batch" / "starts.csv").is_file()


def test_output_names_are_unique_among_several():
    from types import SimpleNamespace

    from foldpath.protein.structure import output_name

    names = []
    for chain_id, path in (("A", "1abc.pdb"), ("B", "1ABC.pdb"), ("B", "pdb1abc.ent"), ("", "1abc.cif"),
                           ("", "x/CTL9.pdb"), ("", "y/ctl9.pdb")):
        names.append(output_name(SimpleNamespace(pdb_id="1ABC", chain_id=chain_id, source=path), names))
    # names that differ in case alone are taken: one folder on some file systems
    assert names == ["1ABC", "1ABC_B", "1ABC_B-2", "1ABC-2", "CTL9", "ctl9-2"]


@pytest.mark.integration
def test_a_batch_of_two_files_of_one_entry_writes_two_folders(data_dir, tmp_path):
    """`foldpath batch --list` of an entry and a renamed copy (one HEADER ID): a folder each, by
    the name that tells them apart, where the second batch went into the first's folder."""
    import shutil

    shutil.copy(data_dir / "1E0L.pdb", tmp_path / "fbp28.pdb")
    (tmp_path / "list.txt").write_text(f"{data_dir / '1E0L.pdb'}\n{tmp_path / 'fbp28.pdb'}\n")
    out = tmp_path / "b"
    assert main(["batch", "--list", str(tmp_path / "list.txt"), "--starts", "2", "--out", str(out),
                 "--quiet"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["1E0L", "fbp28"]
    assert all((out / n / "starts.csv").is_file() for n in ("1E0L", "fbp28"))


@pytest.mark.integration
@pytest.mark.parametrize("command", ["compare", "batch"])
def test_a_folds_notes_are_lines_not_warnings(command, data_dir, tmp_path, capfd):
    """1TIT's native has two C-alphas 2.82 Å apart, so its fold shrinks the radius and says so:
    compare and batch (over starts, each start's fold in a worker) pass that on once, as an
    "ID: note: …" line on stderr, not as Python warnings with their source lines."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main([command, str(data_dir / "1TIT.pdb"), "--starts", "2", "--workers", "2",
                     "--out", str(tmp_path / "c")]) == 0
    err = capfd.readouterr().err
    assert err.count("1TIT: note: the native has C-alpha atoms 2.82 Å apart; radius shrunk") == 1
    assert "UserWarning" not in err
    assert not [w for w in caught if "radius shrunk" in str(w.message)]
