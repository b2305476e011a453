"""Build and execute the notebooks (outputs kept).

    python notebooks/build.py              # all, full size
    python notebooks/build.py 01 03        # some
    FOLDPATH_NB_SMALL=1 ...                # reduced size (what the test runs)

Each notebook reads FOLDPATH_NB_SMALL itself, so the test executes exactly these cells.
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
md = nbformat.v4.new_markdown_cell
code = nbformat.v4.new_code_cell

SETUP = ("%matplotlib inline\nimport os, math, tempfile, json\nfrom pathlib import Path\n"
         "import numpy as np, pandas as pd\nimport matplotlib.pyplot as plt\n"
         "from IPython.display import Image, Markdown, display\n"
         "SMALL = bool(os.environ.get('FOLDPATH_NB_SMALL'))\nDATA = Path('..') / 'data'\n"
         "OUT = Path(tempfile.mkdtemp(prefix='foldpath-nb-'))")

NOTEBOOKS = {
    "01_protein_A": [
        md("# Protein A: from the PDB file to Table 4.1 and Figs. 4.1–4.4\n\n"
           "The whole path of `foldpath fold data/1BDD.pdb --preset thesis --plots`, through the Python API."),
        code(SETUP),
        code("from foldpath.protein import load_chain, apply_regions, fold, FoldParams, pretty\n"
             "chain = apply_regions(load_chain(DATA / '1BDD.pdb'), preset='thesis')\n"
             "print(chain.pdb_id, chain.n_residues, 'residues,', chain.n_dof, 'torsion DOF')\n"
             "print('θ (deg) of α2:', np.degrees(chain.theta[24:30]).round(1))\n"
             "print('φ (deg) of α2:', np.degrees(chain.phi[24:30]).round(1))\n"
             "[(s.name, s.start + 1, s.end + 1) for s in chain.sses]"),
        code("from foldpath.protein.energetics import THESIS  # the thesis's attraction, γ alone\n"
             "res = fold(chain, FoldParams(min_separation=2, **THESIS))\n"
             "print(res.status, res.steps, 'steps, RMSD', round(res.final_rmsd, 3), 'Å, run', round(res.run_seconds * 1e3, 1), 'ms')\n"
             "from foldpath.protein.output import format_table\nprint(format_table(res))\n"
             "print('Sequence:', ', '.join(pretty(s) for s in res.sequence))"),
        md("Table 4.1 of the thesis: α3 (175.7) first, then α1 (177.6) and α2 (183.2); then α2-α3 (211) "
           "and α1-α3 (212); α1-α2 N/A. Same order here; the times are on another clock."),
        code("from foldpath.plot import FoldRecord, contact_map, snapshots, time_series, contact_formation\n"
             "rec = FoldRecord.from_result(res)\nfor f in (contact_map, snapshots, time_series, contact_formation):\n"
             "    fig = f(rec); plt.show()"),
    ],
    "02_statistics": [
        md("# Protein G over perturbed starts: Table 4.4 and Fig. 4.9\n\n"
           "method §5 starts (first 40 % of the extended run, total magnitude 4π), the thesis's contact "
           "rule |i−j| ≥ 2 and regions (`--preset thesis`)."),
        code(SETUP),
        code("from foldpath.protein import load_chain, apply_regions, FoldParams\n"
             "from foldpath.protein.energetics import THESIS  # the thesis's attraction, γ alone\n"
             "from foldpath.protein.batch import BatchSpec, run_batch\n"
             "from foldpath.protein.stats import load_stats\n"
             "chain = apply_regions(load_chain(DATA / '1GB1.pdb'), preset='thesis')\n"
             "N = 20 if SMALL else 248\n"
             "from foldpath.plot import write_batch_figures\n"
             "out = run_batch(chain, BatchSpec(starts=N, seed=1, params=FoldParams(min_separation=2, **THESIS)), OUT / 'gb1', progress=False, figures=write_batch_figures)\n"
             "table, summary = load_stats(out)\nprint(table)\nsummary['status_counts']"),
        md("Thesis, Table 4.4 (248 starts): four sequences, all with the pair order "
           "`α-β2, β3-β4, β1-β2, β1-β4` and β1 first (65 / 22 / 11 / 2 %)."),
        code("df = pd.read_csv(out / 'starts.csv')\n"
             "pairs = df.sequence.str.split().apply(lambda s: ' '.join(x for x in s if '-' in x))\n"
             "print(pairs.value_counts())\ndisplay(Image(filename=str(out / 'gamma_hist.png')))\n"
             "print('mean start γ:', round(df.start_gamma.mean()), 'deg² (thesis: about 3e5)')"),
    ],
    "03_compare": [
        md("# Table 4.5: foldpath beside the thesis's APF and PRM sequences"),
        code(SETUP),
        code("from foldpath.comparison import compare_proteins, markdown_table\n"
             "from foldpath.protein import FoldParams\n"
             "from foldpath.protein.energetics import THESIS  # the thesis's attraction, γ alone\n"
             "ids = ['1BDD', '1GB1'] if SMALL else ['1GB1', '1BDD', '1SRL', '1SHG', '1UBQ']\n"
             "rows = compare_proteins([DATA / f'{i}.pdb' for i in ids], FoldParams(**THESIS), starts=0 if SMALL else 50, out=OUT)\n"
             "display(Markdown(markdown_table(rows)))"),
        md("τ is Kendall's τ-b over the items both sequences contain. 1BDD with the file's HELIX "
           "regions reproduces Table 4.5's `α1, α3, α2, …`; with the thesis's own regions (Table 4.1) it "
           "gives `α3, α1, α2, …`: the thesis's two tables disagree and each region set reproduces one. "
           "1SRL and 1SHG swap one adjacent pair. 1NYF is not shipped (downloaded when online)."),
    ],
    "04_robots_independent": [
        md("# Independent robots (thesis Ch. 2): Figs. 2.1, 2.3–2.8\n\n50 robots of radius 1; goal sets at "
           "the thesis's five tightness levels (eq. 2.7) made by scaling one packed configuration; 100 "
           "random starts on a sphere enclosing every goal set, shared by all scenarios."),
        code(SETUP),
        code("from foldpath.robotics.independent import ExperimentSpec, run_experiment, make_scenarios\n"
             "from foldpath.core.integrate import run_free_bodies\n"
             "RUNS = 3 if SMALL else 100\nP = 12 if SMALL else 50\n"
             "kw = dict(base_tightness=900.0) if SMALL else {}\n"
             "summaries = {}\n"
             "from foldpath.plot import write_sweep_figure\n"
             "for exp in ['tightness', 'noise', 'range', 'range-noise']:\n"
             "    vals = dict(values=(1500.0, 2000.0)) if SMALL and exp == 'tightness' else {}\n"
             "    out = run_experiment(ExperimentSpec(experiment=exp, runs=RUNS, p=P, **kw, **vals), OUT / exp, progress=False, figures=write_sweep_figure)\n"
             "    summaries[exp] = pd.read_csv(out / 'summary.csv')\n"
             "    print(exp); display(summaries[exp][['value', 'success_rate', 'nrl_mean', 'nrl_std', 'nrc_mean', 'collisions_mean', 'min_gap']])\n"
             "    display(Image(filename=str(out / f'{exp}.png')))"),
        code("sc = make_scenarios(P, 1, seed=0, levels=(summaries['tightness'].tightness.iloc[-1],) if SMALL else (5.485,))\n"
             "run = run_free_bodies(sc.starts[0], sc.goals[0], sc.radii, sc.workspace_radius, frame_stride=1)\n"
             "fig = plt.figure(figsize=(12, 3.6))\n"
             "for n, frac in enumerate((0, 0.25, 0.5, 1.0)):\n"
             "    f = int(frac * (len(run.frames) - 1)); ax = fig.add_subplot(1, 4, n + 1, projection='3d')\n"
             "    ax.scatter(*run.frames[f].T, s=12, c=np.arange(P), cmap='viridis'); ax.scatter(*sc.goals[0].T, s=4, c='k', alpha=0.2)\n"
             "    ax.set_title(f'step {run.frame_steps[f]}'); ax.set_xticks([]); ax.set_yticks([]); ax.set_zticks([])\n"
             "fig.suptitle('Fig. 2.1 analogue: robots (coloured) moving to their goals (grey)'); plt.show()"),
        md("**Findings against the thesis** (full size, the tables above). The sweeps use the reading "
           "chosen by the study in docs/method.md §6.1: each robot's own γ (eq. 2.6 as printed) and "
           "noise on every position reading, its own too (eq. 2.9). Noise-free runs converge without a "
           "collision at every level and run nearly straight (nrl 1.0001–1.0013), so Fig. 2.3's fall "
           "with tightness has nothing to act on; nrl rises with noise (Fig. 2.4), falls with the "
           "sensing range (Fig. 2.6), and nrc rises with the range under noise (Fig. 2.7), as the "
           "thesis says; nrc against noise (Fig. 2.5) rises only slightly (4.07 → 4.25 here, flat "
           "within its interval at 40 runs). With noise on every reading some runs never get within "
           "the 1 % tolerance and jitter to the step limit (three quarters at variance 0.20), which is "
           "most of the nrl there. `foldpath robots figures` draws every figure with intervals; the "
           "old reading (`gamma='semi-cooperative', noise_on='others'`) gives a U-shaped nrl against "
           "tightness and flat nrl against noise."),
    ],
    "05_robots_chain": [
        md("# Order-constrained robot chains (thesis Ch. 3): Figs. 3.2, 3.4–3.7\n\n15 robots of radius 1, "
           "link 3; four goal chains near the thesis's tightness values (×0.1); 200 random feasible starts "
           "shared by all scenarios. Partial information: every robot's own potential over the robots "
           "between the lowest and highest order it senses."),
        code(SETUP),
        code("from foldpath.robotics.chain import ChainExperimentSpec, run_chain_experiment, make_chain_scenarios, run_robot_chain\n"
             "from foldpath.core import geometry as G\n"
             "from foldpath.plot import write_sweep_figure\n"
             "RUNS = 3 if SMALL else 200\nsummaries = {}\n"
             "for exp in ['tightness', 'noise', 'range']:\n"
             "    out = run_chain_experiment(ChainExperimentSpec(experiment=exp, runs=RUNS), OUT / exp, progress=False,\n"
             "                               figures=write_sweep_figure)\n"
             "    summaries[exp] = pd.read_csv(out / 'summary.csv')\n"
             "    print(exp); display(summaries[exp][['value', 'tightness', 'success_rate', 'nal_mean', 'nal_std', 'nrc_mean', 'steps_mean']])\n"
             "    display(Image(filename=str(out / f'{exp}.png')))"),
        code("sc = make_chain_scenarios(15, 1, seed=0, levels=(10.001,))\n"
             "m, run = run_robot_chain(sc.starts[0], sc.goals[0], 15, frame_stride=1)\n"
             "L = np.full(14, 3.0)\nfig = plt.figure(figsize=(12, 3.6))\n"
             "for n, frac in enumerate((0, 0.3, 0.6, 1.0)):\n"
             "    f = int(frac * (len(run.frames) - 1)); w = run.frames[f]\n"
             "    x = G.coords_from_torsions(L, w[:13], w[13:], run.poses[f])\n"
             "    ax = fig.add_subplot(1, 4, n + 1, projection='3d'); ax.plot(*x.T, '-o', ms=5)\n"
             "    ax.set_title(f'step {run.frame_steps[f]}'); ax.set_xticks([]); ax.set_yticks([]); ax.set_zticks([])\n"
             "fig.suptitle('Fig. 3.2 analogue: a 15-robot chain reaching its goal conformation and pose'); plt.show()\n"
             "m"),
        md("**Findings against the thesis** (full size): with complete information every chain reaches its "
           "goal conformation and pose without a collision. nal *rises* with tightness (1.03, 1.30, 1.45, 1.46; "
           "Fig. 3.4: falls, except the loosest); nal rises with noise (1.30 → 1.43, Fig. 3.6: the same) and "
           "collisions appear only at the highest variance (nrc 0.03 at 0.02; Fig. 3.5: nrc rises); nal rises "
           "with sensing range (1.14 → 1.21, Fig. 3.7: the same). The loosest goal reaches tightness 8.91, "
           "not 7.964: the generator's straightest feasible chains stop there."),
    ],
    "06_start_sensitivity": [
        md("# Which reading of §4.4.4 gives the thesis's diversity?\n\n"
           "Thesis: protein A, 239 perturbed starts, **two** sequences (60 % `α1, α3, α2, α2-α3, α1-α3`, "
           "40 % `α3, α1, α2, α2-α3, α1-α3`); protein G, 248 starts, **four** sequences, all with the pair "
           "order `α-β2, β3-β4, β1-β2, β1-β4`. The perturbation's total magnitude is printed as \"20φ radians\" "
           "(garbled). Here: sequence frequencies against the total magnitude M and the contact rule "
           "(|i−j| ≥ 2, as the thesis's diagonal strand entries imply, or ≥ 3), method §5 pool, 100 starts "
           "per point, seed 1."),
        code(SETUP),
        code("from foldpath.protein import load_chain, apply_regions, FoldParams, pretty\n"
             "from foldpath.protein.energetics import THESIS  # γ alone, as these were measured\n"
             "from foldpath.protein.batch import BatchSpec, run_batch\n"
             "from foldpath.protein.stats import read_starts, sequence_counts\n"
             "MAGS = {'4π': 4*math.pi} if SMALL else {'π': math.pi, '2π': 2*math.pi, '4π': 4*math.pi, '8π': 8*math.pi, '20π': 20*math.pi}\n"
             "N = 10 if SMALL else 100\nrows = []\n"
             "for pid in ['1BDD', '1GB1']:\n"
             "    ch = apply_regions(load_chain(DATA / f'{pid}.pdb'), preset='thesis')\n"
             "    for sep in (2, 3):\n"
             "        for label, M in MAGS.items():\n"
             "            out = run_batch(ch, BatchSpec(starts=N, seed=1, magnitude=M, params=FoldParams(min_separation=sep, **THESIS)), OUT / f'{pid}-{sep}-{label}', progress=False)\n"
             "            seqs, total = sequence_counts(read_starts(out))\n"
             "            pairs = {' '.join(s for s in seq.split() if '-' in s) for seq, _, _ in seqs}\n"
             "            rows.append(dict(protein=pid, sep=sep, M=label, converged=total, n_sequences=len(seqs),\n"
             "                             top=', '.join(pretty(s) for s in seqs[0][0].split()), top_pct=round(seqs[0][2], 1),\n"
             "                             second_pct=round(seqs[1][2], 1) if len(seqs) > 1 else 0.0, pair_orders=len(pairs)))\n"
             "df = pd.DataFrame(rows)\ndf"),
        md("The same for protein A with the regions of the file's HELIX records (α1 10-19, α2 25-37, "
           "α3 42-55) instead of the thesis's own (9-18, 24-38, 41-57):"),
        code("ch = load_chain(DATA / '1BDD.pdb')\nrows2 = []\n"
             "for sep in (2, 3):\n"
             "    for label, M in MAGS.items():\n"
             "        out = run_batch(ch, BatchSpec(starts=N, seed=1, magnitude=M, params=FoldParams(min_separation=sep, **THESIS)), OUT / f'file-{sep}-{label}', progress=False)\n"
             "        seqs, total = sequence_counts(read_starts(out))\n"
             "        rows2.append(dict(sep=sep, M=label, n_sequences=len(seqs), top=', '.join(pretty(s) for s in seqs[0][0].split()),\n"
             "                          top_pct=round(seqs[0][2], 1), second=', '.join(pretty(s) for s in seqs[1][0].split()) if len(seqs) > 1 else '',\n"
             "                          second_pct=round(seqs[1][2], 1) if len(seqs) > 1 else 0.0))\n"
             "pd.DataFrame(rows2)"),
        code("fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))\n"
             "for ax, pid in zip(axes, ['1BDD', '1GB1']):\n"
             "    for sep in (2, 3):\n"
             "        d = df[(df.protein == pid) & (df.sep == sep)]\n"
             "        ax.plot(d.M, d.n_sequences, marker='o', label=f'|i−j| ≥ {sep}')\n"
             "    ax.set_title(pid); ax.set_xlabel('total magnitude M (rad)'); ax.set_ylabel('distinct sequences'); ax.legend()\n"
             "fig.tight_layout(); plt.show()"),
        md("**Reading** (continuous rule, the thesis's attraction γ alone). With |i−j| ≥ 3 the order moves little; with "
           "|i−j| ≥ 2 (what `--preset thesis` uses) a total magnitude of a few π splits protein A "
           "between the two sequences of Table 4.3 (helix 1 or helix 3 first, α2-α3 always before "
           "α1-α3), and larger M adds rarer helix orders. foldpath's batch default is therefore "
           "**M = 4π**. With the thesis's regions α3 first is the majority. With the file's HELIX "
           "regions and |i−j| ≥ 3 (the defaults), `foldpath batch data/1BDD.pdb --starts 250 --seed 1` "
           "gives Table 4.3's two sequences in about the thesis's proportion only under the thesis's "
           "step rule (`--motion thesis`: 55.2 % α1 first / 44.4 % α3 first; thesis 60 / 40); under the "
           "continuous default 91.2 % start with α1 and 1.2 % with α3. That, and Table 4.5's `α1, α3, "
           "α2` for protein A, suggest the thesis's statistics used the record regions, not Table 4.1's."),
    ],
}


def build(name: str, execute: bool = True, timeout: int = 1800) -> nbformat.NotebookNode:
    """The notebook ``name``, executed unless ``execute`` is False; a cell still running after
    ``timeout`` seconds is an error (nbclient's CellTimeoutError)."""
    nb = nbformat.v4.new_notebook(cells=NOTEBOOKS[name])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    if execute:
        NotebookClient(nb, timeout=timeout, kernel_name="python3",
                       resources={"metadata": {"path": str(HERE)}}).execute()
    return nb


def main(names: list[str]) -> None:
    for name in sorted(NOTEBOOKS):
        if names and not any(name.startswith(n) for n in names):
            continue
        nb = build(name)
        nbformat.write(nb, HERE / f"{name}.ipynb")
        print("wrote", HERE / f"{name}.ipynb", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
