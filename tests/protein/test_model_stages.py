"""The model-stages route (FoldParams.route): the unfolding from the native held in the
two-segment model's nested sets (reverse.held_stages), read backwards. Checked: the
stages' goals and tiers against their definition, the pathway by the path checker on the written
trajectory.pdb, the model's order carried into the formation steps, and the fallback to the
forward route where the model does not apply."""

import importlib
import json

import numpy as np
import pytest
from pathcheck import check_path, read_models

from foldpath.cli import main
from foldpath.protein import FoldParams, fold
from foldpath.protein.energetics import model_energies
from foldpath.protein.fold import extended_start
from foldpath.protein.reverse import close_gaps, held_stages
from foldpath.protein.segments import (contact_residues, nested_contact_sets, nested_contact_times,
                                       nested_native_sets)


def test_held_stages_hold_each_sets_contacts_and_unfold_the_rest(chains):
    ch = chains("1BDD")
    p, nt = ch.n_residues, ch.n_residues - 2
    res = fold(ch, FoldParams(max_steps=1, fallback="none"))
    contacts = res.contacts
    w0 = extended_start(ch)
    small = np.zeros(p, dtype=bool)
    small[24:38] = True  # helix 2
    big = small.copy()
    big[40:57] = True  # and helix 3, apart from it in sequence
    lone = np.zeros(p, dtype=bool)
    lone[0] = True  # no contact inside: no stage
    held = held_stages(ch, contacts, w0, np.array([lone, small, big]), 100.0)
    assert len(held) == 2
    nd = np.linalg.norm(ch.coords[contacts[:, 0]] - ch.coords[contacts[:, 1]], axis=1)
    for (goal, tier), s in zip(held, (big, small)):  # the largest set first
        assert np.array_equal(goal[:nt], ch.torsions[:nt])  # every bond angle stays native
        for t in range(p - 3):  # φ_t about the bond t + 1 → t + 2
            want = ch.torsions[nt + t] if s[t + 1] and s[t + 2] else w0[nt + t]
            assert goal[nt + t] == want
        inside = [k for k, (i, j) in enumerate(contacts) if s[i] and s[j]]
        assert np.array_equal(tier.pairs, contacts[inside])
        assert tier.distances == pytest.approx(nd[inside])
        assert tier.scale == 100.0 and tier.range == 0.0 and np.all(tier.weights == 1.0)


def test_held_stages_take_given_contact_sets(chains):
    """With ``held`` masks a stage's tier holds exactly those contacts; the goal's dihedrals
    follow the residue sets as before."""
    ch = chains("1BDD")
    p, nt = ch.n_residues, ch.n_residues - 2
    contacts = fold(ch, FoldParams(max_steps=1, fallback="none")).contacts
    w0 = extended_start(ch)
    rng = np.random.default_rng(2)
    small = rng.random(len(contacts)) < 0.2
    big = small | (rng.random(len(contacts)) < 0.3)
    masks = np.array([np.zeros(len(contacts), dtype=bool), small, big])
    sets = contact_residues(p, contacts, masks)
    assert not sets[0].any()
    assert np.array_equal(np.flatnonzero(sets[1]), np.unique(contacts[small]))
    held = held_stages(ch, contacts, w0, sets, 50.0, masks)
    assert len(held) == 2  # the empty set gives no stage
    for (goal, tier), m, s in zip(held, (big, small), (sets[2], sets[1])):
        assert np.array_equal(tier.pairs, contacts[m])
        for t in range(p - 3):
            want = ch.torsions[nt + t] if s[t + 1] and s[t + 2] else w0[nt + t]
            assert goal[nt + t] == want


def test_held_stages_hold_each_contact_by_its_weight(chains):
    """With weights, a stage's tier holds each of its contacts in proportion to its weight, scaled
    to mean 1 over the stage, a negative weight as 0 (not held); the route passes the model's
    energies unless --model-hold-weights uniform."""
    ch = chains("1BDD")
    p = ch.n_residues
    contacts = fold(ch, FoldParams(max_steps=1, fallback="none")).contacts
    w0 = extended_start(ch)
    small = np.zeros(p, dtype=bool)
    small[24:38] = True
    big = small.copy()
    big[40:57] = True
    weights = np.random.default_rng(4).normal(1.0, 1.0, len(contacts))  # some negative
    held = held_stages(ch, contacts, w0, np.array([small, big]), 50.0, weights=weights)
    plain = held_stages(ch, contacts, w0, np.array([small, big]), 50.0)
    for (goal, tier), (goal0, tier0), s in zip(held, plain, (big, small)):
        inside = [k for k, (i, j) in enumerate(contacts) if s[i] and s[j]]
        want = np.maximum(weights[inside], 0.0)
        assert np.array_equal(goal, goal0) and np.array_equal(tier.pairs, tier0.pairs)
        assert tier.weights == pytest.approx(want / want.mean())
        assert tier.weights.mean() == pytest.approx(1.0) and np.all(tier.weights[want == 0] == 0)
    assert FoldParams().model_hold_weights == "energy"
    a = fold(ch, FoldParams(route="model-stages"))
    b = fold(ch, FoldParams(route="model-stages", model_hold_weights="uniform"))
    assert a.route["kind"] == b.route["kind"] == "model-stages" and a.steps != b.steps


@pytest.fixture(scope="module")
def staged_1gb1(data_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("stages") / "o"
    assert main(["fold", str(data_dir / "1GB1.pdb"), "--route", "model-stages", "--out",
                 str(out), "--quiet"]) == 0
    return json.loads((out / "summary.json").read_text()), out


def test_the_route_is_a_motion_from_the_start_to_the_native(staged_1gb1, chains):
    s, out = staged_1gb1
    assert s["status"] == "converged" and s["route"]["kind"] == "model-stages"
    phases = s["route"]["unfolding"]["phases"]
    stages = s["parameters"]["model_stages"]
    assert s["route"]["held_stages"] == stages == len(s["route"]["sets"])
    assert [ph["kind"] for ph in phases[:stages]] == ["held"] * stages
    assert phases[-1]["kind"] == "unfold" and phases[-1]["status"] == "converged"
    models = read_models(out / "trajectory.pdb")
    assert len(models) == s["steps"] + 1
    c = check_path(models)
    assert c["max_move"].max() <= 1.0 + 2e-3
    assert c["closest"].min() > 3.0 - 2e-3
    assert any("two-segment model's stages" in n for n in s["notes"])


def _first_and_outside(ch, res, params):
    """The contacts of the route's first stage and those of none, as its model reads them."""
    c = res.contacts
    e = model_energies(ch.residue_names, c, ch.heavy_atom_counts(c))
    if params.model_sets in ("pairs", "contacts"):
        read = nested_contact_sets if params.model_sets == "pairs" else nested_contact_times
        held = read(ch.n_residues, c, e, params.model_stages)
        sets = close_gaps(contact_residues(ch.n_residues, c, held), params.model_fill)
    else:
        sets = nested_native_sets(ch.n_residues, c, e, params.model_stages,
                                  reached=params.model_sets == "reached")
        held = sets[:, c[:, 0]] & sets[:, c[:, 1]]
    return held[0], ~held[-1], [int(x.sum()) for x in sets]


@pytest.mark.parametrize("kind", ["residues", "pairs", "reached", "contacts"])
def test_the_models_first_set_forms_first(chains, kind):
    """The contacts the first stage holds form, on average, before those no stage holds (the
    order the held stages carry), for each reading of the model's stages (three of them: the
    last of the default six holds every contact of protein G)."""
    ch = chains("1GB1")
    params = FoldParams(route="model-stages", model_sets=kind, model_stages=3)
    res = fold(ch, params)
    first = res.run.first_step
    assert np.all(first >= 0)
    in_first, outside, sizes = _first_and_outside(ch, res, params)
    assert in_first.any() and outside.any()
    assert first[in_first].mean() < first[outside].mean()
    assert res.route["sets"] == sizes
    assert res.status == "converged"


def test_the_route_falls_back_where_the_model_does_not_apply(chains, monkeypatch):
    F = importlib.import_module("foldpath.protein.fold")  # the module (the package's name
    monkeypatch.setattr(F, "MAX_RESIDUES", 20)            # ``fold`` is the function)
    res = fold(chains("1BDD"), FoldParams(route="model-stages"))
    assert res.route["kind"] == "forward" and res.status == "converged"
    assert any("route model-stages not taken" in n for n in res.notes)
    res = fold(chains("1BDD"), FoldParams(route="model-stages", bead_cap=0.0))
    assert res.route["kind"] == "forward"


def test_close_gaps_fills_only_the_short_gaps_inside_a_set():
    sets = np.zeros((2, 12), dtype=bool)
    sets[0, [1, 3, 7, 8, 11]] = True  # gaps of 1 (residue 2), 3 (4-6) and 2 (9-10)
    sets[1, [0, 5]] = True            # a gap of 4
    got = close_gaps(sets, 2)
    want = sets.copy()
    want[0, [2, 9, 10]] = True
    assert np.array_equal(got, want)
    assert np.array_equal(close_gaps(sets, 0), sets) and close_gaps(sets, 4)[1, :6].all()
    assert not got[0, 0] and not got[1, 6:].any()  # nothing before the first or after the last
    assert sets[0].sum() == 5  # the input is left as it was


def test_a_chain_whose_contacts_no_stage_holds_still_takes_the_route(chains):
    """A cutoff under which protein A has no native contact: every reading's stages are empty,
    and the route is the free unfolding read backwards."""
    for kind in ("contacts", "pairs"):
        res = fold(chains("1BDD"), FoldParams(route="model-stages", model_sets=kind, cutoff=4.0))
        assert len(res.contacts) == 0 and res.route["kind"] == "model-stages"
        assert res.route["held_stages"] == 0 and res.status == "converged"


def test_route_parameters_are_checked(tmp_path, data_dir, capsys):
    args = ["fold", str(data_dir / "1BDD.pdb"), "--out", str(tmp_path / "o")]
    for choice in (["--route", "sideways"], ["--model-sets", "sideways"]):
        with pytest.raises(SystemExit) as info:
            main([*args, *choice])
        assert info.value.code == 2
        assert "invalid choice" in capsys.readouterr().err
    for bad in (["--model-stages", "0"], ["--model-hold", "0"], ["--model-stage-work", "0"],
                ["--model-fill", "-1"]):
        assert main([*args, *bad]) == 2
        assert not (tmp_path / "o").exists()
        assert "--model-" in capsys.readouterr().err
