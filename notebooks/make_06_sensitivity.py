"""Build and execute notebooks/06_start_sensitivity.ipynb (outputs kept).

    python notebooks/make_02_sensitivity.py
"""
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
cells = [
    nbformat.v4.new_markdown_cell(
        "# Which reading of §4.4.4 gives the thesis's diversity?\n\n"
        "Thesis: protein A, 239 perturbed starts, **two** sequences (60 % `α1, α3, α2, α2-α3, α1-α3`, "
        "40 % `α3, α1, α2, α2-α3, α1-α3`); protein G, 248 starts, **four** sequences, all with the pair "
        "order `α-β2, β3-β4, β1-β2, β1-β4`. The perturbation's total magnitude is printed as \"20φ radians\" "
        "(garbled). Here: sequence frequencies against the total magnitude M and the contact rule "
        "(|i−j| ≥ 2, as the thesis's diagonal strand entries imply, or ≥ 3), SPEC §5 pool (first 40 % "
        "of the extended run), 100 starts per point, seed 1."),
    nbformat.v4.new_code_cell(
        "import math, tempfile\nfrom pathlib import Path\nimport pandas as pd\n"
        "from foldpath.protein import load_chain, apply_regions, FoldParams\n"
        "from foldpath.protein.batch import BatchSpec, run_batch\n"
        "from foldpath.protein.stats import _frame, sequence_counts\n"
        "from foldpath.protein.contacts import pretty\n"
        "DATA = Path('..') / 'data'\n"
        "MAGS = {'π': math.pi, '2π': 2*math.pi, '4π': 4*math.pi, '8π': 8*math.pi, '20π': 20*math.pi}\n"
        "N = 100\n"
        "rows = []\n"
        "for pid in ['1BDD', '1GB1']:\n"
        "    ch = apply_regions(load_chain(DATA / f'{pid}.pdb'), preset='thesis')\n"
        "    for sep in (2, 3):\n"
        "        for label, M in MAGS.items():\n"
        "            with tempfile.TemporaryDirectory() as tmp:\n"
        "                out = run_batch(ch, BatchSpec(starts=N, seed=1, magnitude=M, params=FoldParams(min_separation=sep)), Path(tmp)/'b', progress=False)\n"
        "                seqs, total = sequence_counts(_frame(out))\n"
        "            pairs = {' '.join(s for s in seq.split() if '-' in s) for seq, _, _ in seqs}\n"
        "            rows.append(dict(protein=pid, sep=sep, M=label, converged=total, n_sequences=len(seqs),\n"
        "                             top=', '.join(pretty(s) for s in seqs[0][0].split()), top_pct=round(seqs[0][2], 1),\n"
        "                             second_pct=round(seqs[1][2], 1) if len(seqs) > 1 else 0.0, pair_orders=len(pairs)))\n"
        "df = pd.DataFrame(rows)\ndf"),
    nbformat.v4.new_code_cell(
        "%matplotlib inline\nimport matplotlib.pyplot as plt\n"
        "fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))\n"
        "for ax, pid in zip(axes, ['1BDD', '1GB1']):\n"
        "    for sep in (2, 3):\n"
        "        d = df[(df.protein == pid) & (df.sep == sep)]\n"
        "        ax.plot(d.M, d.n_sequences, marker='o', label=f'|i−j| ≥ {sep}')\n"
        "    ax.set_title(pid); ax.set_xlabel('total magnitude M (rad)'); ax.set_ylabel('distinct sequences')\n"
        "    ax.legend()\n"
        "fig.tight_layout(); plt.show()"),
    nbformat.v4.new_markdown_cell(
        "**Reading.** With |i−j| ≥ 3 the order hardly moves; with |i−j| ≥ 2 (what `--preset thesis` uses) "
        "a total magnitude of a few π splits protein A between the two sequences of Table 4.3 "
        "(helix 1 or helix 3 first, α2-α3 always before α1-α3), and larger M adds rarer helix orders. "
        "foldpath's batch default is therefore **M = 4π** with the thesis's own contact rule under "
        "`--preset thesis`. The thesis's 60/40 split favours α1 first; here α3 first is the majority: "
        "the split's direction is not reproduced, its two members are."),
]
nb = nbformat.v4.new_notebook(cells=cells)
nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
NotebookClient(nb, timeout=1200, kernel_name="python3", resources={"metadata": {"path": str(HERE)}}).execute()
nbformat.write(nb, HERE / "06_start_sensitivity.ipynb")
print("wrote", HERE / "06_start_sensitivity.ipynb")
