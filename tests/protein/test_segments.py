"""The two-segment model (foldpath.protein.segments) against a plain enumeration of every
residue state, and its unit times on chains built so that the answer is known."""

import itertools
import math

import numpy as np
import pytest

from foldpath.protein.experiments import Unit, agreement, baseline_times
from foldpath.protein.energetics import HELIX_PROPENSITY, RT, helix_costs
from foldpath.protein.segments import (LOOP_CLOSURE, MAX_RESIDUES, contact_residues,
                                       contact_times, native_probabilities,
                                       nested_contact_sets, nested_contact_times,
                                       nested_native_sets, residue_times, segment_model,
                                       segment_unit_times)


def _runs(bits):
    """The native segments of a 0/1 tuple, as (first, last) pairs."""
    out, start = [], None
    for i, b in enumerate(bits + (0,)):
        if b and start is None:
            start = i
        elif not b and start is not None:
            out.append((start, i - 1))
            start = None
    return out


def _states(n, contacts, energies, costs=None):
    """Every state of at most two native segments, by visiting all 2^n residue states: (0/1
    tuple, native count, each contact formed or not, free energy written out from its
    definition; ``costs``: each native residue's own cost beside q)."""
    q = sum(energies) / n
    costs = np.zeros(n) if costs is None else costs
    for bits in itertools.product((0, 1), repeat=n):
        runs = _runs(bits)
        if len(runs) > 2:
            continue
        formed = [bool(bits[i] and bits[j]) for i, j in contacts]
        g = (q * sum(bits) + sum(c for c, b in zip(costs, bits) if b)
             - sum(e for e, f in zip(energies, formed) if f))
        if len(runs) == 2:
            (_, b1), (a2, _) = runs
            if any(f and i <= b1 < j for (i, j), f in zip(contacts, formed)):
                g += LOOP_CLOSURE * math.log(a2 - b1 - 1)
        yield bits, sum(bits), formed, g


def _reference(n, contacts, energies, units, at=-1, costs=None):
    """Z(k), each unit's mean formed probability against k and, at k = ``at``, each residue's
    probability of being native."""
    Z = np.zeros(n + 1)
    share = np.zeros((len(units), n + 1))
    residues = np.zeros(n)
    for bits, k, formed, g in _states(n, contacts, energies, costs):
        wt = math.exp(-g)
        Z[k] += wt
        for u, idx in enumerate(units):
            share[u, k] += wt * np.mean([formed[c] for c in idx])
        if k == at:
            residues += wt * np.array(bits)
    return Z, share / Z, residues / Z[at]


def _heaviest(n, contacts, energies, k):
    """The segments (a1, b1, a2, b2; −1, −1 for one) of the lowest-G state of k native residues."""
    g, bits = min((g, bits) for bits, kk, _, g in _states(n, contacts, energies) if kk == k)
    runs = _runs(bits)
    return runs[0] + (runs[1] if len(runs) == 2 else (-1, -1))


def _joint(n, contacts, energies, k, i, j):
    """P(residues i and j both native | k native)."""
    num = den = 0.0
    for bits, kk, _, g in _states(n, contacts, energies):
        if kk == k:
            den += math.exp(-g)
            num += math.exp(-g) * (bits[i] and bits[j])
    return num / den


def test_model_against_every_state_enumerated():
    rng = np.random.default_rng(3)
    n = 11
    pairs = [(i, j) for i in range(n) for j in range(i + 3, n)]
    pick = rng.choice(len(pairs), size=14, replace=False)
    contacts = np.array([pairs[k] for k in sorted(pick)])
    energies = rng.uniform(0.5, 4.0, len(contacts))
    units = [np.array([0, 1, 2]), np.array([5, 9]), np.arange(len(contacts))]
    m = segment_model(n, contacts, energies, units, at_top=True)
    Z, want, residues = _reference(n, [tuple(c) for c in contacts], list(energies), units, m.top)
    assert m.G == pytest.approx(-np.log(Z), abs=1e-10)
    assert m.units == pytest.approx(want, abs=1e-12)
    assert m.G[0] == 0.0 and m.G[n] == pytest.approx(0.0, abs=1e-12)  # the folding midpoint
    assert m.top == 1 + int(np.argmax(-np.log(Z[1:n])))
    assert m.residues == pytest.approx(residues, abs=1e-12)
    at = native_probabilities(n, contacts, energies, [2, m.top, n])
    assert at[1] == pytest.approx(residues, abs=1e-12)
    assert at[0] == pytest.approx(_reference(n, [tuple(c) for c in contacts], list(energies),
                                             units, 2)[2], abs=1e-12)
    assert at[2] == pytest.approx(np.ones(n))
    assert m.top_state == _heaviest(n, contacts, energies, m.top)
    # a contact's probability at the top: the residues' joint probability there
    i, j = contacts[0]
    assert m.pairs[i, j] == pytest.approx(_joint(n, contacts, energies, m.top, i, j), abs=1e-12)


def test_a_strongly_bound_long_range_pair_forms_before_its_loop():
    # residues 0-2 pair with 17-19 by strong contacts; the loop 6-13 holds weak local ones.
    # A torsion flow would form the loop's contacts first (the chain between must be native);
    # the model closes the loop over a disordered segment and forms the pairing first
    n = 20
    strong = [(0, 19), (1, 18), (2, 17), (0, 18), (1, 19), (2, 18)]
    weak = [(6, 9), (7, 10), (8, 11), (9, 12), (10, 13)]
    contacts = np.array(strong + weak)
    energies = np.array([6.0] * len(strong) + [1.0] * len(weak))
    t = segment_unit_times(n, contacts, energies, [np.arange(6), np.arange(6, 11)])
    assert t[0] < t[1]
    # with the weights swapped the loop's contacts come first
    t = segment_unit_times(n, contacts, energies[::-1].copy(), [np.arange(6), np.arange(6, 11)])
    assert t[1] < t[0]


def test_segments_baseline_is_the_models_unit_order():
    ids = tuple(str(i) for i in range(1, 21))
    names = ["LEU", "ILE", "PHE"] + ["ALA"] * 14 + ["LEU", "VAL", "ILE"]
    contacts = np.array([(0, 19), (1, 18), (2, 17), (6, 9), (7, 10), (8, 11)])
    units = [Unit("X", "A", "ends", (((1, ""), (3, "")), ((18, ""), (20, ""))), "early"),
             Unit("X", "A", "loop", (((6, ""), (13, "")),), "late")]
    t = baseline_times(ids, contacts, units, "segments", names)
    assert t["ends"][1] == 3 and t["loop"][1] == 3
    assert agreement(units, t) == (1.0, 1)  # hydrophobic ends before the alanine loop
    # the loop's residues packed by many heavy atoms, the ends' by few: the loop first
    t = baseline_times(ids, contacts, units, "segments", names, np.array([1, 1, 1, 30, 30, 30]))
    assert agreement(units, t) == (0.0, 1)
    with pytest.raises(ValueError, match="residue names"):
        baseline_times(ids, contacts, units, "segments")
    long_ids = tuple(str(i) for i in range(MAX_RESIDUES + 1))
    t = baseline_times(long_ids, contacts, units[1:], "segments", ["ALA"] * len(long_ids))
    assert math.isnan(t["loop"][0])  # no model past MAX_RESIDUES


def test_model_refuses_mismatched_input():
    with pytest.raises(ValueError):
        segment_model(5, np.array([[0, 3]]), np.array([1.0, 2.0]))
    with pytest.raises(ValueError):
        segment_model(5, np.array([[3, 0]]), np.array([1.0]))


def _random_chain(n, seed, size=12):
    """``size`` random native contacts (|i − j| ≥ 3) of an n-residue chain and their energies."""
    rng = np.random.default_rng(seed)
    pairs = [(i, j) for i in range(n) for j in range(i + 3, n)]
    pick = rng.choice(len(pairs), size=size, replace=False)
    return np.array([pairs[q] for q in sorted(pick)]), rng.uniform(0.5, 4.0, size)


def test_nested_sets_are_the_enumerated_probabilities_accumulated():
    """S_j: the residues native with probability ≥ ½ among the states of round(j·n/(k + 1))
    native residues, or in an earlier set (the plain enumeration's probabilities)."""
    n, k = 11, 4
    contacts, energies = _random_chain(n, 5)
    sets = nested_native_sets(n, contacts, energies, k)
    assert sets.shape == (k, n) and sets.dtype == bool
    want = np.zeros(n, dtype=bool)
    for j in range(1, k + 1):
        at = round(j * n / (k + 1))
        residues = _reference(n, [tuple(c) for c in contacts], list(energies), [], at)[2]
        want = want | (residues >= 0.5)
        assert np.array_equal(sets[j - 1], want)
    assert all(np.all(sets[j] >= sets[j - 1]) for j in range(1, k))
    with pytest.raises(ValueError):
        nested_native_sets(n, contacts, energies, 0)


def test_nested_contact_sets_are_the_enumerated_joint_probabilities_accumulated():
    """H_j: the contacts whose residues are native together with probability ≥ ½ among the
    states of round(j·n/(k + 1)) native residues, or in an earlier set (the plain enumeration)."""
    n, k = 11, 4
    contacts, energies = _random_chain(n, 8)
    held = nested_contact_sets(n, contacts, energies, k)
    assert held.shape == (k, len(contacts)) and held.dtype == bool
    want = np.zeros(len(contacts), dtype=bool)
    for j in range(1, k + 1):
        at = round(j * n / (k + 1))
        joint = np.array([_joint(n, [tuple(c) for c in contacts], list(energies), at, a, b)
                          for a, b in contacts])
        want = want | (joint >= 0.5)
        assert np.array_equal(held[j - 1], want)
    assert held.any() and not held[0].all()  # the draw is not degenerate
    res = contact_residues(n, contacts, held)
    for j in range(k):
        assert np.array_equal(np.flatnonzero(res[j]), np.unique(contacts[held[j]]))
    with pytest.raises(ValueError):
        nested_contact_sets(n, contacts, energies, 0)


def test_residue_costs_and_times_against_every_state_enumerated():
    """A residue's own cost beside q enters G as written; a residue's time is the smallest k at
    which its enumerated probability of being native reaches ½."""
    n = 11
    contacts, energies = _random_chain(n, 8, size=14)
    costs = np.random.default_rng(2).normal(0.0, 1.5, n)
    units = [np.array([0, 1, 2]), np.arange(len(contacts))]
    m = segment_model(n, contacts, energies, units, costs=costs)
    cl = [tuple(c) for c in contacts]
    Z, want, _ = _reference(n, cl, list(energies), units, costs=costs)
    assert m.G == pytest.approx(-np.log(Z), abs=1e-10)
    assert m.units == pytest.approx(want, abs=1e-12)
    assert not np.allclose(m.units, segment_model(n, contacts, energies, units).units)
    for c in (None, costs):
        prob = np.array([_reference(n, cl, list(energies), [], k, c)[2] for k in range(1, n + 1)])
        want_t = np.argmax(prob >= 0.5 - 1e-12, axis=0) + 1
        assert np.array_equal(residue_times(n, contacts, energies, costs=c), want_t)
    assert native_probabilities(n, contacts, energies, [4], costs=costs)[0] == pytest.approx(
        _reference(n, cl, list(energies), [], 4, costs)[2], abs=1e-12)
    with pytest.raises(ValueError, match="costs"):
        segment_model(n, contacts, energies, costs=np.zeros(n - 1))
    with pytest.raises(ValueError, match="costs"):
        segment_model(n, contacts, energies, costs=np.full(n, np.nan))


def test_a_uniform_cost_shifts_g_by_k_and_leaves_the_order():
    """One cost c for every residue adds c·k to every state of k native residues: G(k) moves by
    c·k and nothing read at a fixed k changes."""
    n, c = 12, 0.7
    contacts, energies = _random_chain(n, 4)
    a = segment_model(n, contacts, energies, [np.arange(5)])
    b = segment_model(n, contacts, energies, [np.arange(5)], costs=np.full(n, c))
    assert b.G == pytest.approx(a.G + c * np.arange(n + 1), abs=1e-10)
    assert b.units == pytest.approx(a.units, abs=1e-12)
    assert np.array_equal(residue_times(n, contacts, energies, costs=np.full(n, c)),
                          residue_times(n, contacts, energies))


def test_reached_sets_hold_the_residues_whose_time_has_come():
    """S_j of the ``reached`` reading: the residues whose probability of being native has
    reached ½ at some k ≤ round(j·n/(k + 1)) (the enumeration's probabilities)."""
    n, k = 11, 3
    contacts, energies = _random_chain(n, 2)
    sets = nested_native_sets(n, contacts, energies, k, reached=True)
    plain = nested_native_sets(n, contacts, energies, k)
    assert not np.array_equal(sets, plain)  # a chain on which the two readings differ
    cl = [tuple(c) for c in contacts]
    prob = np.array([_reference(n, cl, list(energies), [], kk)[2] for kk in range(1, n + 1)])
    for j in range(1, k + 1):
        at = round(j * n / (k + 1))
        assert np.array_equal(sets[j - 1], np.any(prob[:at] >= 0.5 - 1e-12, axis=0))
    # a superset of the plain reading's sets, stage by stage
    assert np.all(sets >= plain)


def test_contact_times_are_the_enumerated_joint_probabilities_first_reaching_a_half():
    """A contact's time: the smallest k at which its two residues are native together with
    probability ≥ ½ in the plain enumeration (n when only the native state has it); the
    ``contacts`` sets hold the contacts whose time is at most the stage's k."""
    n, k = 11, 3
    for seed in (8, 2):
        contacts, energies = _random_chain(n, seed, size=14)
        cl = [tuple(c) for c in contacts]
        joint = np.array([[_joint(n, cl, list(energies), kk, a, b) for a, b in cl]
                          for kk in range(1, n + 1)])
        want = np.argmax(joint >= 0.5 - 1e-12, axis=0) + 1
        t = contact_times(n, contacts, energies)
        assert np.array_equal(t, want)
        assert len(set(t)) > 2  # contacts that form at different k: the draw is not degenerate
        held = nested_contact_times(n, contacts, energies, k)
        for j in range(1, k + 1):
            assert np.array_equal(held[j - 1], want <= round(j * n / (k + 1)))
    # one pass with a residue cost agrees with the cost's enumeration too
    costs = np.random.default_rng(4).normal(0.0, 1.5, n)
    joint = np.array([[_joint_costs(n, cl, list(energies), kk, a, b, costs) for a, b in cl]
                      for kk in range(1, n + 1)])
    assert np.array_equal(contact_times(n, contacts, energies, costs=costs),
                          np.argmax(joint >= 0.5 - 1e-12, axis=0) + 1)
    with pytest.raises(ValueError):
        contact_times(0, contacts[:0], energies[:0])
    assert nested_contact_times(n, contacts[:0], energies[:0], k).shape == (k, 0)  # no contact


def _joint_costs(n, contacts, energies, k, i, j, costs):
    num = den = 0.0
    for bits, kk, _, g in _states(n, contacts, energies, costs):
        if kk == k:
            den += math.exp(-g)
            num += math.exp(-g) * (bits[i] and bits[j])
    return num / den


def test_helix_costs_by_hand():
    """An ideal helix (3.8 Å C-alpha steps, 1.5 Å rise, 100° a residue) then a straight run: the
    trace finds the helix; its residues cost their propensity / RT, the others 0, shifted to sum
    0 over the chain (or over the helix residues alone)."""
    t = np.arange(14)
    r = 2.3
    helix = np.stack([r * np.cos(np.radians(100 * t)), r * np.sin(np.radians(100 * t)), 1.5 * t], 1)
    step = np.array([0.0, 0.0, 3.8])
    tail = helix[-1] + step * np.arange(1, 7)[:, None]
    coords = np.vstack([helix, tail])
    names = ["ALA", "LEU", "GLY", "GLU", "LYS"] * 4
    c = helix_costs(names, coords)
    from foldpath.protein.sse import assign_from_trace
    inside = np.zeros(20, dtype=bool)
    for kind, a, b in assign_from_trace(coords):
        if kind == "a":
            inside[a:b + 1] = True
    assert inside[2:12].all() and not inside[-3:].any()
    # the scale as Pace & Scholtz (1998) give it, kcal/mol relative to alanine
    assert [HELIX_PROPENSITY[x] for x in ("ALA", "LEU", "GLU", "LYS", "GLY", "PRO")] == [
        0.0, 0.21, 0.40, 0.26, 1.00, 3.16]
    raw = np.where(inside, [HELIX_PROPENSITY[x] / RT for x in names], 0.0)
    assert c == pytest.approx(raw - raw.mean(), abs=1e-12)
    h = helix_costs(names, coords, alpha=2.0, center="helices")
    want = np.where(inside, 2 * raw - (2 * raw[inside]).mean(), 0.0)
    assert h == pytest.approx(want, abs=1e-12)
    with pytest.raises(ValueError, match="center"):
        helix_costs(names, coords, center="sideways")
