"""Figures of a fold and of a batch (thesis Figs. 4.1-4.4, 4.9) as matplotlib Figure objects.

Each plot function takes a :class:`FoldRecord` (arrays, no library objects) and returns a
``matplotlib.figure.Figure``; :func:`save_fold_figures` writes them as PNG and SVG. A record comes
from a :class:`~foldpath.protein.fold.FoldResult` or from a folder written by ``foldpath fold``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "FoldRecord", "contact_map", "snapshots", "time_series", "contact_formation",
    "sequence_bars", "save_fold_figures", "save_batch_figures", "FOLD_FIGURES", "profile",
    "profile_plot", "gamma_hist", "write_batch_figures", "sweep_figure", "write_sweep_figure", "interval_figure",
]

FOLD_FIGURES = ("contact_map", "snapshots", "time_series", "contact_formation", "profile")
_SSE_COLORS = {"a": "#d62728", "b": "#1f77b4"}


def _figure(**kw):
    """A matplotlib Figure made without pyplot: no backend is chosen or changed, so a notebook's
    own backend stays as it was; the CLI alone writes files (``Figure.savefig``)."""
    from matplotlib.figure import Figure

    return Figure(**kw)


def _greek(name: str) -> str:
    from .protein.contacts import pretty

    return pretty(name)


@dataclass
class FoldRecord:
    """What the figures need. Coordinates in Å, steps as integers.

    native : (p, 3); frames : (F, p, 3) superposed on the native; frame_steps : (F,);
    sses : list of (name, start, end) 0-based; series : dict of arrays per step;
    contacts : (c, 2); first_step : (c,); cutoff : Å; title : str.
    """

    native: np.ndarray
    frames: np.ndarray
    frame_steps: np.ndarray
    sses: list
    series: dict
    contacts: np.ndarray
    first_step: np.ndarray
    cutoff: float
    title: str

    @classmethod
    def from_result(cls, res) -> "FoldRecord":
        ch = res.chain
        return cls(
            native=np.asarray(ch.coords), frames=res.trajectory(),
            frame_steps=np.asarray(res.run.frame_steps), sses=[(s.name, s.start, s.end) for s in ch.sses],
            series=res.run.series, contacts=res.contacts, first_step=res.run.first_step,
            cutoff=res.params.cutoff, title=f"{ch.pdb_id} chain {ch.chain_label}",
        )

    @classmethod
    def from_dir(cls, folder: str | Path) -> "FoldRecord":
        from .protein.io import read_fold_arrays

        return cls(**read_fold_arrays(folder))


def _sse_bands(ax, sses, p, axis="both"):
    for name, a, b in sses:
        color = _SSE_COLORS.get(name[:1], "#7f7f7f")
        if axis in ("both", "x"):
            ax.axvspan(a - 0.5, b + 0.5, ymin=0, ymax=0.025, color=color, clip_on=False)
        if axis in ("both", "y"):
            ax.axhspan(a - 0.5, b + 0.5, xmin=0, xmax=0.025, color=color, clip_on=False)


def contact_map(rec: FoldRecord):
    """Native contact map (Fig. 4.1 right): lower triangle the native contacts, upper triangle
    coloured by the step each first formed; SSEs marked along both axes."""
    p = len(rec.native)
    fig = _figure(figsize=(5.6, 5), dpi=110)
    ax = fig.subplots()
    i, j = rec.contacts[:, 0], rec.contacts[:, 1]
    ax.scatter(i, j, s=9, marker="s", color="#444444", label="native contact")
    formed = rec.first_step >= 0
    sc = ax.scatter(j[formed], i[formed], s=9, marker="s", c=rec.first_step[formed], cmap="coolwarm")
    fig.colorbar(sc, ax=ax, label="first-formation step")
    for name, a, b in rec.sses:
        color = _SSE_COLORS.get(name[:1], "#7f7f7f")
        for f in (ax.axvspan, ax.axhspan):
            f(a - 0.5, b + 0.5, color=color, alpha=0.08)
        ax.text((a + b) / 2, p + 0.5, _greek(name), ha="center", va="bottom", fontsize=8, color=color)
        ax.text(p + 0.5, (a + b) / 2, _greek(name), ha="left", va="center", fontsize=8, color=color)
    ax.set_xlim(-0.5, p - 0.5)
    ax.set_ylim(-0.5, p - 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("residue index i", labelpad=14)
    ax.set_ylabel("residue index j", labelpad=14)
    ax.set_title(f"{rec.title}: native contacts (C-alpha < {rec.cutoff:g} Å)", fontsize=10, pad=16)
    ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    return fig


def _colors_by_sse(p, sses):
    col = np.array(["#9e9e9e"] * p, dtype=object)
    for name, a, b in sses:
        col[a : b + 1] = _SSE_COLORS.get(name[:1], "#7f7f7f")
    return col


def snapshots(rec: FoldRecord, fractions=(0.0, 0.2, 0.4, 0.6, 0.8, 1.0)):
    """C-alpha trace at chosen fractions of the run, coloured by SSE, native faint (Fig. 4.2)."""
    p = len(rec.native)
    last = int(rec.frame_steps[-1]) if len(rec.frame_steps) else 0
    cols = _colors_by_sse(p, rec.sses)
    fig = _figure(figsize=(3.2 * len(fractions), 3.4), dpi=100)
    for n, frac in enumerate(fractions):
        want = frac * last
        f = int(np.argmin(np.abs(rec.frame_steps - want)))
        x = rec.frames[f]
        ax = fig.add_subplot(1, len(fractions), n + 1, projection="3d")
        ax.plot(*rec.native.T, color="#000000", alpha=0.2, lw=2)
        for k in range(p - 1):
            ax.plot(*x[k : k + 2].T, color=cols[k], lw=1.8)
        ax.set_title(f"step {int(rec.frame_steps[f])} ({frac:.0%})", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_zticks([])
    fig.suptitle(f"{rec.title}: snapshots (helices red, strands blue, native grey)", fontsize=10)
    fig.tight_layout()
    return fig


def time_series(rec: FoldRecord):
    """γ, β (as log β), φ̌ and k on shared step axes (Fig. 4.3)."""
    s = rec.series
    steps = np.arange(len(s["gamma"]))
    fig = _figure(figsize=(6, 7), dpi=110)
    axes = fig.subplots(4, 1, sharex=True)
    axes[0].semilogy(steps, s["gamma"], color="#1f77b4")
    axes[0].set_ylabel("γ (deg²)")
    axes[1].plot(steps, s["log_beta"], color="#2ca02c")
    axes[1].set_ylabel("log β (ln Å²)")
    axes[2].plot(steps, s["phi_check"], color="#d62728")
    axes[2].set_ylabel("φ̌")
    axes[3].semilogy(steps, s["k"], color="#9467bd", drawstyle="steps-post")
    axes[3].set_ylabel("k")
    axes[3].set_xlabel("step")
    axes[0].set_title(f"{rec.title}: the APF along the path", fontsize=10)
    fig.tight_layout()
    return fig


def _pair_rows(rec: FoldRecord):
    names = [n for n, _, _ in rec.sses]
    el = np.full(len(rec.native), -1)
    for e, (_, a, b) in enumerate(rec.sses):
        el[a : b + 1] = e
    rows = {}
    for c, (i, j) in enumerate(rec.contacts):
        a, b = el[i], el[j]
        if a < 0 or b < 0:
            continue
        a, b = min(a, b), max(a, b)
        key = names[a] if a == b else f"{names[a]}-{names[b]}"
        rows.setdefault((a != b, a, b, key), []).append(c)
    return {k[3]: rows[k] for k in sorted(rows)}  # elements first, then pairs


def contact_formation(rec: FoldRecord):
    """For every element pair the fraction of its native contacts formed at each stored frame
    (blue → red, Fig. 4.4), and Q(t) below."""
    rows = _pair_rows(rec)
    keys = list(rows)
    x = rec.frames
    d = np.linalg.norm(x[:, rec.contacts[:, 0]] - x[:, rec.contacts[:, 1]], axis=2) if len(rec.contacts) else np.zeros((len(x), 0))
    formed = d < rec.cutoff
    heat = np.array([formed[:, rows[k]].mean(axis=1) for k in keys]) if keys else np.zeros((1, len(x)))
    fig = _figure(figsize=(7, 1.2 + 0.32 * max(len(keys), 3) + 2), dpi=110)
    ax, axq = fig.subplots(2, 1,
                                  sharex=True, gridspec_kw={"height_ratios": [max(len(keys), 3), 3]})
    steps = rec.frame_steps
    extent = (steps[0] - 0.5, steps[-1] + 0.5, max(len(keys), 1) - 0.5, -0.5)  # no pair: one blank row
    im = ax.imshow(heat, aspect="auto", cmap="coolwarm", vmin=0, vmax=1, extent=extent, interpolation="nearest")
    ax.set_yticks(range(len(keys)))
    ax.set_yticklabels([_greek(k) for k in keys], fontsize=8)
    ax.set_title(f"{rec.title}: native contacts formed, per element pair", fontsize=10)
    fig.colorbar(im, ax=[ax, axq], label="fraction formed", shrink=0.8)
    axq.plot(np.arange(len(rec.series["Q"])), rec.series["Q"], color="#333333")
    axq.set_ylim(0, 1.05)
    axq.set_ylabel("Q")
    axq.set_xlabel("step")
    return fig


def profile_plot(fraction, sses, title: str, std=None, labels=None):
    """Per-residue formation profile at Q = 0.5 along the sequence, the SSE map beneath it.

    fraction : (p,) in [0, 1], NaN for a residue without native contacts; std : (p,) or None
    (over starts); sses : (name, start, end) 0-based; labels : residue numbers for the axis."""
    fraction = np.asarray(fraction, dtype=float)
    p = len(fraction)
    fig = _figure(figsize=(7.5, 3.2), dpi=110)
    ax, axs = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [6, 1]})
    x = np.arange(p)
    ok = np.isfinite(fraction)
    ax.bar(x[ok], fraction[ok], width=0.85, color="#4a7fb5", label="fraction formed")
    if std is not None:
        std = np.asarray(std, dtype=float)
        e = ok & np.isfinite(std)
        ax.errorbar(x[e], fraction[e], yerr=std[e], fmt="none", ecolor="#333333", lw=0.6)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("native contacts\nformed at Q = 0.5", fontsize=8)
    ax.set_title(f"{title}: formation profile", fontsize=10)
    for name, a, b in sses:
        color = _SSE_COLORS.get(name[:1], "#7f7f7f")
        axs.axvspan(a - 0.5, b + 0.5, color=color)
        axs.text((a + b) / 2, 0.5, _greek(name), ha="center", va="center", fontsize=7, color="white")
    axs.set_yticks([])
    axs.set_xlim(-0.5, p - 0.5)
    axs.set_xlabel("residue")
    if labels is not None:
        ticks = x[:: max(1, p // 10)]
        axs.set_xticks(ticks)
        axs.set_xticklabels([str(labels[t]) for t in ticks], fontsize=7)
    fig.tight_layout()
    return fig


def profile(rec: FoldRecord):
    """The formation profile of one fold (``contacts.formation_profile``)."""
    from .protein.contacts import formation_profile

    frac, _, t_star = formation_profile(len(rec.native), rec.contacts, rec.first_step, rec.series["Q"])
    when = f" (step {t_star})" if t_star >= 0 else " (Q never reaches 0.5)"
    return profile_plot(frac, rec.sses, rec.title + when)


def sequence_bars(sequences: list[tuple[str, int, float]], title: str):
    """Bar chart of sequence frequencies over a batch."""
    labels = [", ".join(_greek(s) for s in seq.split()) for seq, _, _ in sequences]
    pct = [p for _, _, p in sequences]
    fig = _figure(figsize=(7, 0.6 + 0.42 * max(len(labels), 2)), dpi=110)
    ax = fig.subplots()
    ax.barh(range(len(labels)), pct, color="#4a7fb5")
    ax.set_yticks(range(len(labels)))
    ax.set_yticklabels(labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("starts (%)")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def _save(fig, folder: Path, name: str) -> list[Path]:
    out = []
    for ext in ("png", "svg"):
        f = folder / f"{name}.{ext}"
        fig.savefig(f, dpi=110 if ext == "png" else None)
        out.append(f)
    return out


def save_fold_figures(rec: FoldRecord, folder: str | Path) -> list[Path]:
    folder = Path(folder)
    files = []
    for name in FOLD_FIGURES:
        files += _save(globals()[name](rec), folder, name)
    return files


def gamma_hist(gammas):
    """Histogram of the perturbed starts' γ against the native (Fig. 4.9)."""
    g = np.asarray(gammas, dtype=float)
    g = g[np.isfinite(g)]
    fig = _figure(figsize=(5, 3.5), dpi=120)
    ax = fig.subplots()
    ax.hist(g, bins=30, color="#4a7fb5", edgecolor="white")
    ax.set_xlabel("γ of the start against the native (deg²)")
    ax.set_ylabel("starts")
    ax.set_title(f"Perturbed starts (n = {len(g)}), Fig. 4.9")
    fig.tight_layout()
    return fig


def write_batch_figures(folder: str | Path) -> Path:
    """gamma_hist.png of a batch folder (written when the batch completes)."""
    import os

    from .protein.io import read_starts

    folder = Path(folder)
    path = folder / "gamma_hist.png"
    tmp = path.with_name(path.stem + ".tmp.png")
    gamma_hist(read_starts(folder)["start_gamma"]).savefig(tmp)
    os.replace(tmp, path)
    return path


def sweep_figure(summ, xlabel: str, metrics=("nrl",), x="value"):
    """A robot sweep's metrics (mean ± std per swept value) against the swept value."""
    fig = _figure(figsize=(4.6 * len(metrics), 3.6), dpi=110)
    axes = fig.subplots(1, len(metrics), squeeze=False)
    for ax, m in zip(axes[0], metrics):
        ax.errorbar(summ[x], summ[f"{m}_mean"], yerr=summ[f"{m}_std"].fillna(0), marker="o", capsize=4)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{m} (mean ± std)")
    fig.tight_layout()
    return fig


def interval_figure(means, x: str, metric: str, xlabel: str, title: str):
    """Per swept value the mean of a metric with its 95 % interval (``means``: a DataFrame with
    the x column, mean and ci, as ``robotics.trends.level_means`` gives)."""
    fig = _figure(figsize=(4.8, 3.6), dpi=110)
    ax = fig.subplots()
    ax.errorbar(means[x], means["mean"], yerr=means["ci"].fillna(0), marker="o", capsize=4)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"{'success rate' if metric == 'success' else metric} (mean, 95 % CI)")
    ax.set_title(title, fontsize=9)
    if x == "value" and means[x].max() / max(means[x].min(), 1e-12) > 20:
        ax.set_xscale("log")
    fig.tight_layout()
    return fig


def write_sweep_figure(folder: str | Path, spec, summ) -> Path:
    """<experiment>.png of a robot sweep folder, as ``spec.figure()`` describes it."""
    xlabel, metrics, x = spec.figure()
    path = Path(folder) / f"{spec.experiment}.png"
    sweep_figure(summ, xlabel, metrics, x).savefig(path)
    return path


def save_batch_figures(folder: str | Path, out: str | Path | None = None) -> list[Path]:
    """sequence_bars (and profile) of the batch in ``folder``, as PNG and SVG, written into
    ``out`` (default: the batch folder itself)."""
    from .protein.io import read_starts
    from .protein.stats import sequence_counts

    folder = Path(folder)
    out = folder if out is None else Path(out)
    rows, total = sequence_counts(read_starts(folder))
    files = _save(sequence_bars(rows[:15], f"Formation sequences over {total} converged starts"),
                  out, "sequence_bars")
    if (folder / "profile.csv").exists() and (folder / "batch.json").exists():
        from .protein.io import read_profile

        prof = read_profile(folder / "profile.csv")
        ident = json.loads((folder / "batch.json").read_text())
        sses = [(n, int(a), int(b)) for n, (a, b) in ident["elements"].items()]  # 0-based
        files += _save(profile_plot(prof["fraction"], sses, f"{ident['pdb']}, mean over starts",
                                    std=prof["std"], labels=prof["residue"]), out, "profile")
    return files
