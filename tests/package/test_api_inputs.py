"""The library's own checks of what a caller passes: each bad value is a FoldpathError naming
it (never a numpy or numba error from inside, never a silent reading), and the values that are
only unusual still work."""

import math

import numpy as np
import pytest

import foldpath
from foldpath.errors import ParameterError
from foldpath.robotics.chain import ChainExperimentSpec, run_robot_chain
from foldpath.robotics.independent import ExperimentSpec, run_one


@pytest.fixture(scope="module")
def chain(data_dir):
    return foldpath.load(data_dir / "1BDD.pdb")


@pytest.mark.parametrize("start, says", [
    (np.full(115, np.nan), "start angle 0 is not finite"),
    (np.r_[np.zeros(114), np.inf], "start angle 114 is not finite"),
    (np.zeros(115, complex), "real numbers"),
    ("extended", "real numbers"),
])
def test_a_start_that_is_not_real_finite_angles_is_refused(chain, start, says):
    with pytest.raises(ParameterError, match=says):
        foldpath.fold(chain, start=start, max_steps=5)


def test_a_start_given_as_a_list_of_numbers_folds(chain):
    assert foldpath.fold(chain, start=[3.0] * 115, max_steps=5).steps == 5


@pytest.mark.parametrize("field, value, says", [
    ("wrap_phi", "no", "wrap_phi must be True or False"),
    ("auto_order", None, "auto_order must be a tuple of names"),
    ("auto_order", "flip", "auto_order must be a tuple of names"),
])
def test_flags_and_name_lists_take_only_their_type(field, value, says):
    with pytest.raises(ParameterError, match=says):
        foldpath.FoldParams(**{field: value})
    assert foldpath.FoldParams(auto_order=["flip"]).auto_order == ("flip",)


@pytest.mark.parametrize("kw, says", [
    ({"seed": "x"}, "seed must be a whole number ≥ 0"),
    ({"seed": -1}, "seed must be a whole number ≥ 0"),
    ({"seed": 2.5}, "seed must be a whole number ≥ 0"),
    ({"starts": 2.5}, "starts must be a whole number"),
    ({"magnitude": "x"}, "magnitude must be a number"),
])
def test_a_batch_refuses_a_seed_or_count_that_is_not_a_whole_number(chain, kw, says):
    with pytest.raises(ParameterError, match=says):
        foldpath.batch(chain, **{"starts": 2, **kw})


def test_compare_takes_one_target_given_as_a_string(data_dir, monkeypatch):
    """A single path or ID is one protein, not one per character."""
    import foldpath.comparison as C

    seen = []
    monkeypatch.setattr(C, "compare_proteins", lambda targets, *a, **k: seen.append(targets) or [])
    foldpath.compare(str(data_dir / "1BDD.pdb"))
    foldpath.compare(data_dir / "1BDD.pdb")
    assert seen == [[str(data_dir / "1BDD.pdb")], [data_dir / "1BDD.pdb"]]


@pytest.mark.parametrize("spec", [ExperimentSpec, ChainExperimentSpec])
@pytest.mark.parametrize("kw, says", [
    ({"max_steps": -1}, "max_steps must be a whole number"),
    ({"p": 10**6}, "p must be a whole number"),
    ({"runs": 2.5}, "runs must be a whole number"),
    ({"values": (math.nan,)}, "values must be a tuple of numbers"),
    ({"base_tightness": math.nan}, "base_tightness must be finite"),
    ({"seed": "x"}, "seed must be a whole number"),
])
def test_robot_sweeps_refuse_what_the_command_line_refuses(spec, kw, says):
    with pytest.raises(ParameterError, match=says):
        spec(**kw)


def test_robot_runs_refuse_a_negative_step_budget_before_the_kernel():
    """max_steps = -1 sized the kernel's records below nothing: it wrote outside them."""
    goals = np.array([[0, 0, 0], [5, 0, 0], [0, 5, 0]], float)
    start = np.array([[20, 0, 0], [0, 20, 0], [0, 0, 20]], float)
    for kw, says in (({"max_steps": -1}, "max_steps"), ({"noise_variance": -1.0}, "noise_variance"),
                     ({"step": math.nan}, "step and near_goal")):
        with pytest.raises(ParameterError, match=says):
            run_one(goals, start, np.ones(3), 30.0, **kw)
    with pytest.raises(ParameterError, match="radii must be finite"):
        run_one(goals, start, np.array([1.0, math.nan, 1.0]), 30.0)
    assert run_one(goals, start, np.ones(3), 30.0, max_steps=50)["steps"] <= 50
    w = np.full(2 * 6 - 5, 2.0)
    with pytest.raises(ParameterError, match="noise_variance must be finite"):
        run_robot_chain(w, w, 6, noise_variance=-0.1)
    with pytest.raises(ParameterError, match="link finite and > 0"):
        run_robot_chain(w, w, 6, link=0.0)


@pytest.mark.parametrize("kw, says", [
    ({"path_or_id": None}, "load needs a file or an ID"),
    ({"path_or_id": ""}, "load needs a file or an ID"),
    ({"chain": 1}, "chain must be text"),
    ({"residues": (10, 50)}, "residues must be text"),
    ({"model": "x"}, "model must be a whole number"),
])
def test_load_names_an_argument_of_the_wrong_type(data_dir, kw, says):
    with pytest.raises(ParameterError, match=says):
        foldpath.load(**{"path_or_id": data_dir / "1BDD.pdb", **kw})


@pytest.mark.parametrize("damage", ["json", "trajectory", "contacts"])
def test_read_of_a_damaged_or_partial_fold_folder_is_one_error(chain, tmp_path, damage):
    out = tmp_path / "f"
    foldpath.fold(chain, max_steps=20).save(out)
    if damage == "json":
        (out / "summary.json").write_text("{not json")
    else:
        (out / {"trajectory": "trajectory.pdb", "contacts": "contacts.csv"}[damage]).unlink()
    with pytest.raises(ParameterError, match="damaged|is missing") as e:
        foldpath.read(out)
    assert str(out) in str(e.value)
