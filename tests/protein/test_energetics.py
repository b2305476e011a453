"""Sequence-specific burial weights: the contact-energy table and the weights it gives, against
the shipped CSV read with the csv module and a plain loop over angles and contacts."""

import csv
from pathlib import Path

import numpy as np
import pytest

from foldpath.errors import ParameterError
from foldpath.protein import load_chain, native_contacts
from foldpath.protein.energetics import angle_weights, contact_energies, model_energies
from foldpath.protein.params import FoldParams


def _table(data_dir):
    with open(data_dir / "contact_energies_mj1996.csv") as fh:
        rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    names = rows[0][1:]
    return {(r[0], names[k]): float(v) for r in rows[1:] for k, v in enumerate(r[1:])}


def test_energy_table_is_symmetric_and_favourable(data_dir):
    e = _table(data_dir)
    assert len(e) == 400
    assert all(e[a, b] == e[b, a] for a, b in e)
    assert max(e.values()) < 0  # every pair attracts in the 1996 table
    assert e["LEU", "LEU"] == -7.37 and e["LYS", "LYS"] == -0.12  # its extremes


def test_contact_energies_read_the_table_by_residue_name(data_dir):
    e = _table(data_dir)
    names = ["LEU", "MSE", "LYS", "XYZ", "PHE", "GLY"]
    contacts = np.array([[0, 4], [1, 5], [2, 4], [3, 0]])
    got = contact_energies(names, contacts)
    mean = np.mean(list(e.values()))
    want = [-e["LEU", "PHE"], -e["MET", "GLY"], -e["LYS", "PHE"], -mean]  # MSE is Met; XYZ unknown
    np.testing.assert_allclose(got, want)


def _loop_weights(contacts, p, counts, a, b):
    """(1 + weighted burial)^a (1 + span)^b, mean 1, by a plain loop (θ_t turns about bead t+1,
    φ_t about the bond t+1 → t+2; span: a contact with one bead at or before t, the other at
    or after t + 2 (θ) or t + 3 (φ))."""
    n = [sum(w for (i, j), w in zip(contacts, counts) if bead in (i, j)) for bead in range(p)]
    out = []
    for t in range(p - 2):
        spn = sum(1 for i, j in contacts if min(i, j) <= t and max(i, j) >= t + 2)
        out.append((1 + n[t + 1]) ** a * (1 + spn) ** b)
    for t in range(p - 3):
        spn = sum(1 for i, j in contacts if min(i, j) <= t and max(i, j) >= t + 3)
        out.append((1 + 0.5 * (n[t + 1] + n[t + 2])) ** a * (1 + spn) ** b)
    out = np.array(out)
    return out * len(out) / out.sum()


def test_burial_counts_weigh_each_contact_in_the_burial_count():
    contacts = np.array([[0, 4], [1, 6], [2, 7], [3, 7], [0, 7]])
    counts = np.array([0.5, 2.0, 1.0, 0.25, 1.25])
    got = angle_weights(contacts, 8, burial=1.0, span=0.5, burial_counts=counts)
    np.testing.assert_allclose(got, _loop_weights(contacts.tolist(), 8, counts, 1.0, 0.5))
    np.testing.assert_allclose(angle_weights(contacts, 8, burial=1.0, span=0.5),
                               _loop_weights(contacts.tolist(), 8, np.ones(5), 1.0, 0.5))


def test_fold_params_mj_burial_uses_the_residues_energies(chains):
    from foldpath.protein import fold

    ch = chains("1BDD")
    c = fold(ch, FoldParams(max_steps=1)).contacts
    e = contact_energies(ch.residue_names, c)
    p = FoldParams(angle_burial=1.0, angle_span=0.5, burial_weights="mj")
    got = p.gamma_weights(c, ch.coords, ch.residue_names)
    np.testing.assert_allclose(got, _loop_weights(c.tolist(), ch.n_residues, e / e.mean(), 1.0, 0.5))
    # counted plainly, the same chain's weights differ (protein A's contacts are not all alike)
    plain = FoldParams(angle_burial=1.0, angle_span=0.5).gamma_weights(c, ch.coords)
    assert np.max(np.abs(plain - got)) > 1e-3
    with pytest.raises(ParameterError):
        p.gamma_weights(c, ch.coords)  # the energies need the names
    with pytest.raises(ParameterError):
        FoldParams(burial_weights="charge")


def test_fold_params_contact_range_reaches_the_tier_and_is_checked():
    c = np.array([[0, 4], [1, 7], [2, 9]])
    d = np.array([5.0, 6.0, 6.5])
    assert FoldParams(contact_scale=1.0).contact_tier(c, d, 10).range == 0.0  # harmonic by default
    tier = FoldParams(contact_scale=2.0, contact_range=4.0).contact_tier(c, d, 10)
    assert (tier.scale, tier.range) == (2.0, 4.0)
    assert FoldParams(contact_range=4.0).contact_tier(c, d, 10) is None  # no scale: no tier
    for bad in (-1.0, float("inf"), float("nan")):
        with pytest.raises(ParameterError):
            FoldParams(contact_scale=1.0, contact_range=bad)


def test_energy_weights_by_a_plain_loop_over_each_beads_contacts(data_dir):
    """angle_energy: m^E, m a bead's mean −e over its native contacts (beads with contacts
    averaging 1, a bead without any 1), θ_t reading bead t + 1 and φ_t the mean of t + 1, t + 2."""
    from foldpath.protein.energetics import mean_contact_energy

    contacts = np.array([[0, 4], [1, 6], [2, 7], [3, 7], [0, 7]])
    e = np.array([7.0, 1.0, 2.0, 4.0, 0.5])
    p = 9  # bead 5 and bead 8 have no contact
    raw = []
    for bead in range(p):
        mine = [v for (i, j), v in zip(contacts.tolist(), e) if bead in (i, j)]
        raw.append(sum(mine) / len(mine) if mine else None)
    mean = np.mean([v for v in raw if v is not None])
    m = [1.0 if v is None else v / mean for v in raw]
    np.testing.assert_allclose(mean_contact_energy(contacts, e, p), m)
    want = np.array([m[t + 1] for t in range(p - 2)]
                    + [0.5 * (m[t + 1] + m[t + 2]) for t in range(p - 3)]) ** 2
    got = angle_weights(contacts, p, energy=2.0, energies=e)
    np.testing.assert_allclose(got, want * len(want) / want.sum())
    # with burial beside it, the product of the two (each as the loop says), mean 1
    both = angle_weights(contacts, p, burial=1.0, energy=2.0, energies=e)
    prod = _loop_weights(contacts.tolist(), p, np.ones(5), 1.0, 0.0) * want
    np.testing.assert_allclose(both, prod * len(prod) / prod.sum())
    with pytest.raises(ValueError, match="energies"):
        angle_weights(contacts, p, energy=1.0)


def test_fold_params_energy_weights_use_the_residues_names(chains):
    from foldpath.protein import fold

    ch = chains("1BDD")
    c = fold(ch, FoldParams(max_steps=1)).contacts
    e = contact_energies(ch.residue_names, c)
    got = FoldParams(angle_burial=0.0, angle_energy=1.0).gamma_weights(c, ch.coords,
                                                                         ch.residue_names)
    np.testing.assert_allclose(got, angle_weights(c, ch.n_residues, energy=1.0, energies=e))
    with pytest.raises(ParameterError):
        FoldParams(angle_energy=1.0).gamma_weights(c, ch.coords)
    for field in ("angle_energy", "angle_burial", "angle_span", "angle_stiffness"):
        for bad in (-1.0, float("nan"), float("inf")):
            with pytest.raises(ParameterError, match="finite"):
                FoldParams(**{field: bad})


def test_the_unfoldings_weights_are_the_reciprocal_of_the_forward_flows(chains):
    from foldpath.protein import fold

    ch = chains("1BDD")
    c = fold(ch, FoldParams(max_steps=1)).contacts
    p = FoldParams()  # burial weights forward, their reciprocal in the unfolding
    fwd = p.gamma_weights(c, ch.coords, ch.residue_names)
    un = p.unfold_angle_weights(c, ch.coords, ch.residue_names)
    np.testing.assert_allclose(un * fwd, len(fwd) / np.sum(1.0 / fwd))  # u_i ∝ 1 / c_i
    np.testing.assert_allclose(un.mean(), 1.0)
    assert np.argmax(un) == np.argmin(fwd) and np.argmin(un) == np.argmax(fwd)
    assert FoldParams(unfold_weights="none").unfold_angle_weights(c, ch.coords) is None
    assert FoldParams(angle_burial=0.0).unfold_angle_weights(c, ch.coords) is None  # γ alone
    with pytest.raises(ParameterError):
        FoldParams(unfold_weights="inverse")


def _heavy_atoms_by_residue(path):
    """{residue number: [(x, y, z) of each heavy atom]} read from the ATOM lines by their columns
    (first altloc or blank only), without Biopython."""
    out = {}
    for line in Path(path).read_text().splitlines():
        if line.startswith("ATOM") and line[16] in " A" and line[76:78].strip() not in ("H", "D"):
            out.setdefault(int(line[22:26]), []).append(
                (float(line[30:38]), float(line[38:46]), float(line[46:54])))
    return out


def test_heavy_atom_counts_against_a_plain_loop_over_the_pdb_lines(data_dir):
    ch = load_chain(data_dir / "1BDD.pdb")
    atoms = _heavy_atoms_by_residue(data_dir / "1BDD.pdb")
    xyz = [np.array(atoms[int(r)]) for r in ch.residue_ids]
    pairs = [(i, j) for i in range(ch.n_residues) for j in range(i + 1, ch.n_residues)]
    want = np.array([int((np.linalg.norm(xyz[i][:, None] - xyz[j][None], axis=2) <= 4.5).sum())
                     for i, j in pairs])
    got = ch.heavy_atom_counts(np.array(pairs)[:, ::-1])  # either order of the two residues
    assert want.sum() > 500 and np.array_equal(got, want)


@pytest.mark.parametrize("kept", [(" CA ",), (" N  ", " CA ", " C  ", " O  ", " CB ")])
def test_a_file_without_side_chains_has_no_heavy_atom_counts(tmp_path, data_dir, kept):
    """C-alpha-only and backbone + C-beta models: no count, the model reads −e_ij alone."""
    cut = tmp_path / "cut.pdb"
    cut.write_text("".join(l for l in (data_dir / "1BDD.pdb").read_text().splitlines(keepends=True)
                           if not l.startswith("ATOM") or l[12:16] in kept))
    ch = load_chain(cut)
    c = native_contacts(ch.coords, 7.0, 3)
    assert ch.heavy_atom_counts(c) is None
    assert np.array_equal(model_energies(ch.residue_names, c, None),
                          contact_energies(ch.residue_names, c))


def test_heavy_atom_counts_refuse_residues_outside_the_chain(data_dir):
    ch = load_chain(data_dir / "1BDD.pdb")
    n = ch.n_residues
    with pytest.raises(ValueError, match="contact indices"):
        ch.heavy_atom_counts(np.array([[2, n]]))
    with pytest.raises(ValueError, match="contact indices"):
        ch.heavy_atom_counts(np.array([[-1, 5]]))
    assert ch.heavy_atom_counts(np.zeros((0, 2), dtype=np.int64)).shape == (0,)


def test_model_energies_are_mj_times_atom_count_at_the_mj_total():
    names = ["LEU", "ALA", "GLY", "PHE", "LYS", "ILE"]
    c = np.array([(0, 3), (1, 4), (2, 5), (0, 5)])
    counts = np.array([12, 0, 3, 7])
    mj = contact_energies(names, c)
    e = model_energies(names, c, counts)
    assert e.sum() == pytest.approx(mj.sum()) and e[1] == 0.0
    touch = counts > 0
    ratio = e[touch] / (mj[touch] * counts[touch])
    assert np.allclose(ratio, ratio[0])
    assert np.array_equal(model_energies(names, c, np.zeros(4)), mj)  # none in contact: MJ alone
