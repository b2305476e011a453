"""The attraction's parameters have one source (protein/energetics.py): every one is a
FoldParams field with that default, an option of fold, batch and compare whose unset value is
that default, and --preset thesis gives the thesis's values."""

import dataclasses
import math

import numpy as np
import pytest

from foldpath.cli import build_parser
from foldpath.cli.options import fold_params
from foldpath.protein.energetics import DEFAULTS, THESIS
from foldpath.protein.fold import FoldParams


def _params(argv):
    args = build_parser().parse_args(argv)
    return fold_params(args, preset_sep=False)


@pytest.mark.parametrize("command", [["fold", "x.pdb"], ["batch", "x.pdb"], ["compare", "1BDD"]])
def test_every_attraction_parameter_has_one_default_everywhere(command):
    fields = {f.name: f.default for f in dataclasses.fields(FoldParams)}
    got = _params(command)
    for name, value in DEFAULTS.items():
        assert fields[name] == value
        assert getattr(got, name) == value
        option = "--" + name.replace("_", "-")
        other = {"contact_weights": "burial", "burial_weights": "mj"}.get(name, "0.5")
        changed = _params(command + [option, other])
        assert getattr(changed, name) == (other if name in ("contact_weights", "burial_weights") else 0.5)
    thesis = _params(command + ["--preset", "thesis"])
    assert all(getattr(thesis, k) == v for k, v in THESIS.items())


# --- one parameter model: every FoldParams field is one declaration (protein/params.py) from
# which its option, default, choices and help, the core records and summary.json are derived

from foldpath.api import _params as api_params  # noqa: E402
from foldpath.cli.options import MOTION_THESIS  # noqa: E402
from foldpath.errors import ParameterError  # noqa: E402
from foldpath.protein.params import GROUPS, PROTEIN_DEFAULTS, RECORDS, option_name  # noqa: E402

FIELDS = dataclasses.fields(FoldParams)
COMMANDS = [["fold", "x.pdb"], ["batch", "x.pdb"], ["compare", "1BDD"]]
# what a command fixes instead of offering: a batch and a comparison keep no frames
FIXED = {"fold": {}, "batch": {"frame_stride": 1}, "compare": {"frame_stride": 1}}


def _subparser(name):
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return sub.choices[name]


def _other(f):
    """A valid value of field ``f`` other than its default."""
    d, choices = f.default, f.metadata["choices"]
    if isinstance(d, bool):
        return True
    if isinstance(d, tuple):
        return tuple(reversed(d))
    if isinstance(d, str):
        return next(c for c in choices if c != d)
    return d + 1 if isinstance(d, int) else d + 0.5


def _text(v):
    return ",".join(v) if isinstance(v, tuple) else str(v)


def test_every_field_is_declared_once_with_its_doc():
    for f in FIELDS:
        assert f.metadata.get("help"), f"{f.name} has no doc"
        assert f.metadata["group"] in GROUPS, f.name
        if f.metadata["to"]:
            record = RECORDS[f.metadata["to"]]
            core = f.metadata["core"] or f.name
            assert core in {g.name for g in dataclasses.fields(record)}, f.name
    assert list(FoldParams().as_dict()) == [f.name for f in FIELDS]  # summary.json, by name


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_every_field_has_an_option_with_the_same_default(command):
    parser = _subparser(command[0])
    actions = {a.dest: a for a in parser._actions}
    fixed = FIXED[command[0]]
    help_text = parser.format_help()
    for f in FIELDS:
        if f.name in fixed:
            continue
        a = actions.get(f.name)
        assert a is not None, f"{f.name}: no option in `foldpath {command[0]}`"
        assert option_name(f) in a.option_strings and option_name(f) in help_text
        assert a.default is None, f"{option_name(f)} has a default of its own"
        shown = _text(f.default) if not isinstance(f.default, (bool, float)) else None
        if shown is not None:
            assert f"(default {shown}" in " ".join(a.help.split()), f.name
        if f.metadata["choices"] and not isinstance(f.default, tuple):
            assert tuple(a.choices) == tuple(f.metadata["choices"])
    got = _params(command)
    assert got == dataclasses.replace(FoldParams(), **fixed)


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_every_option_sets_its_field_and_nothing_else(command):
    base = _params(command)
    for f in FIELDS:
        if f.name in FIXED[command[0]]:
            continue
        v = _other(f)
        argv = [option_name(f)] if isinstance(v, bool) else [option_name(f), _text(v)]
        got = _params(command + argv)
        assert got == dataclasses.replace(base, **{f.name: v}), f.name


def test_core_defaults_are_the_records_unless_named_with_a_reason():
    for f in FIELDS:
        to = f.metadata["to"]
        if not to:
            assert f.name not in PROTEIN_DEFAULTS
            continue
        core = getattr(RECORDS[to], f.metadata["core"] or f.name)
        if f.name in PROTEIN_DEFAULTS:
            value, reason = PROTEIN_DEFAULTS[f.name]
            assert f.default == value != core and len(reason) > 20, f.name
        else:
            assert f.default == core, f"{f.name}: {f.default} here, {core} in the core"
    assert set(PROTEIN_DEFAULTS) <= {f.name for f in FIELDS if f.metadata["to"]}


def test_the_core_records_are_built_by_keyword_from_every_field():
    base = FoldParams()
    built = {"step": base.step_rule(), "escape": base.escape_policy()}
    for f in FIELDS:
        to = f.metadata["to"]
        if not to:
            continue
        v = _other(f)
        changed = dataclasses.replace(base, **{f.name: v})
        rec = changed.step_rule() if to == "step" else changed.escape_policy()
        core = f.metadata["core"] or f.name
        assert getattr(rec, core) == v, f.name
        others = {g.name for g in dataclasses.fields(rec)} - {core, "max_work", "max_steps"}
        assert all(getattr(rec, k) == getattr(built[to], k) for k in others), f.name
    assert base.escape_policy().max_work == 2 * base.max_steps  # 0: the fold's work budget


def test_every_field_is_an_api_keyword():
    for f in FIELDS:
        assert getattr(api_params(None, {f.name: _other(f)}), f.name) == _other(f)
    with pytest.raises(ParameterError, match="unknown fold parameter"):
        api_params(None, {"no_such_parameter": 1})


def test_bad_values_are_named_by_their_options():
    with pytest.raises(ParameterError, match="--unfold-phase-work must be ≥ 1"):
        _params(["fold", "x.pdb", "--unfold-phase-work", "0"])
    with pytest.raises(ParameterError, match="--rmsd-tol must be finite and ≥ 0"):
        _params(["fold", "x.pdb", "--rmsd-tol", "-1"])
    with pytest.raises(ParameterError, match="--bead-cap must be > 0"):
        _params(["fold", "x.pdb", "--bead-cap", "0"])


def test_motion_and_preset_thesis():
    thesis = _params(["fold", "x.pdb", "--motion", "thesis"])
    assert all(getattr(thesis, k) == v for k, v in MOTION_THESIS.items())
    assert _params(["fold", "x.pdb", "--motion", "thesis", "--fallback", "unfold"]).fallback == "unfold"
    args = build_parser().parse_args(["fold", "x.pdb", "--preset", "thesis"])
    assert fold_params(args, preset_sep=True).min_separation == 2
    assert fold_params(args, preset_sep=False).min_separation == 3  # compare's preset


@pytest.mark.parametrize("name", [f.name for f in FIELDS if f.type == "int"])
def test_whole_number_fields_take_whole_floats_and_refuse_the_rest(name):
    """A whole float (from JSON, 4e4) is the int it is; a fraction, NaN, a bool or text is a
    ParameterError naming the field, never a TypeError inside the run."""
    v = getattr(FoldParams(), name) + 1
    p = FoldParams(**{name: float(v)})
    assert type(getattr(p, name)) is int and getattr(p, name) == v
    assert type(getattr(FoldParams(**{name: np.int32(v)}), name)) is int
    for bad in (v + 0.5, math.nan, True, str(v)):
        with pytest.raises(ParameterError, match=f"{name} must be a whole number"):
            FoldParams(**{name: bad})


@pytest.mark.parametrize("name", [f.name for f in FIELDS if f.type == "float"])
def test_real_number_fields_are_floats_whatever_number_type_is_given(name):
    """An int or a numpy number is the float it is (an int would make numba compile every kernel
    that takes it again); a bool or text is a ParameterError naming the field."""
    v = getattr(FoldParams(), name)
    whole = int(v) if float(v).is_integer() else None
    if whole is not None:
        p = FoldParams(**{name: whole})
        assert type(getattr(p, name)) is float and getattr(p, name) == v
    assert type(getattr(FoldParams(**{name: np.float32(v)}), name)) is float
    for bad in (True, str(v)):
        with pytest.raises(ParameterError, match=f"{name} must be a number"):
            FoldParams(**{name: bad})
