"""Execute every notebook in reduced size (FOLDPATH_NB_SMALL=1) with nbclient."""

import sys
from pathlib import Path

import pytest

NB = Path(__file__).resolve().parents[2] / "notebooks"
sys.path.insert(0, str(NB))

pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
import build  # noqa: E402
import nbformat  # noqa: E402

pytestmark = pytest.mark.integration


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(build.NOTEBOOKS))
def test_notebook_executes_small(name, monkeypatch, tmp_path):
    monkeypatch.setenv("FOLDPATH_NB_SMALL", "1")
    monkeypatch.setenv("TMPDIR", str(tmp_path))  # the notebook's output folder, removed with it
    nb = build.build(name, timeout=300)  # a cell takes under a minute here: a stuck one fails
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
    assert (NB / f"{name}.ipynb").exists(), "the executed full-size notebook is committed"


@pytest.mark.parametrize("name", sorted(build.NOTEBOOKS))
def test_the_committed_notebook_has_the_cells_the_builder_executes(name):
    """The test above executes build.py's cells: they must be the committed notebook's own, or
    what is tested is not what a reader runs."""
    committed = nbformat.read(NB / f"{name}.ipynb", as_version=4)
    built = build.build(name, execute=False)
    assert [(c.cell_type, c.source) for c in built.cells] == \
        [(c.cell_type, c.source) for c in committed.cells]
