"""``foldpath report``: one self-contained HTML page (figures embedded as base64 PNG, tables as
HTML tables, a pathway player per fold: viewer.py) and a Markdown version, for fold folders,
batch folders, or several of each. The page loads nothing from anywhere."""

from __future__ import annotations

import base64
import csv
import html
import json
import shutil
from pathlib import Path

from .protein.io import folder_kind, read_profile, reading

__all__ = ["build_report", "folder_kind"]


def _csv_rows(path: Path) -> list[list[str]]:
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def _html_table(rows: list[list[str]]) -> str:
    if not rows:
        return "<p>(empty)</p>"
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows[1:])
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _md_table(rows: list[list[str]]) -> str:
    if not rows:
        return "(empty)"
    out = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
    out += ["| " + " | ".join(r) + " |" for r in rows[1:]]
    return "\n".join(out)


def _fold_section(folder: Path, figdir: Path, tag: str):
    from .plot import FOLD_FIGURES, FoldRecord, save_fold_figures
    from .protein.contacts import pretty
    from .protein.output import format_seconds

    s = json.loads((folder / "summary.json").read_text())
    tmp = figdir / tag
    tmp.mkdir(parents=True, exist_ok=True)
    save_fold_figures(FoldRecord.from_dir(folder), tmp)
    facts = [["quantity", "value"],
             ["structure", f"{s['pdb']} chain {s['chain']}, residues {s['residues']}"],
             ["p (DOF)", f"{s['n_residues']} ({s['n_dof']})"], ["start", str(s["start"])],
             ["status", s["status"]], ["steps", str(s["steps"])],
             ["final RMSD (Å)", f"{s['final_rmsd']:.3f}"], ["run time", format_seconds(s["run_seconds"])],
             ["native contacts", f"{s['contacts_formed']} of {s['n_contacts']} formed"],
             ["escapes kept", str(s.get("n_escapes", 0))],
             ["elements from", s["elements_source"]]]
    table = _csv_rows(folder / "formation_table.csv")
    table = [table[0][:2] + [pretty(c) for c in table[0][2:]]] + [[pretty(r[0])] + r[1:] for r in table[1:]]
    seq = ", ".join(s["sequence_pretty"])
    figs = [(name, tmp / f"{name}.png") for name in FOLD_FIGURES]
    ids = s["residue_ids"]
    elements = {n: (ids.index(a), ids.index(b)) for n, (a, b) in s["elements"].items()}
    tables = [("Formation table (mean first-formation step)", table)]
    if (folder / "profile.csv").exists():
        tables.append((PROFILE_CAPTION, _profile_rows(folder / "profile.csv", elements)))
    from .viewer import player_data, player_html

    player = player_html(player_data(FoldRecord.from_dir(folder)), script=False)
    return f"Fold: {s['pdb']} ({folder})", facts, tables, seq, figs, player


PROFILE_CAPTION = "Formation profile: native contacts formed when Q first reaches 0.5, by element"


def _profile_rows(path: Path, elements: dict) -> list[list[str]]:
    """Per element (0-based start, end): its residues and the mean of the profile over them."""
    import numpy as np

    from .protein.contacts import pretty

    prof = read_profile(path)
    over = prof["std"] is not None
    rows = [["element", "residues", "mean fraction formed"] + (["std over starts"] if over else [])]
    for name, (a, b) in elements.items():
        v = prof["fraction"][a:b + 1]
        v = v[np.isfinite(v)]
        sd = prof["std"][a:b + 1] if prof["std"] is not None else np.array([])
        sd = sd[np.isfinite(sd)]
        rows.append([pretty(name), f"{prof['residue'][a]}-{prof['residue'][b]}",
                     f"{v.mean():.2f}" if len(v) else "N/A"]
                    + ([f"{sd.mean():.2f}" if len(sd) else ""] if over else []))
    return rows


def _batch_section(folder: Path, figdir: Path, tag: str):
    from .plot import save_batch_figures
    from .protein.stats import write_stats

    tmp = figdir / tag
    tmp.mkdir(parents=True, exist_ok=True)
    if not (folder / "summary.json").exists():  # a batch still running: its statistics so far,
        stats = tmp / "statistics"  # worked out in the report's folder, not the batch's
        stats.mkdir()
        for name in ("starts.csv", "batch.json", "profile.csv"):
            if (folder / name).exists():
                shutil.copy(folder / name, stats / name)
        write_stats(stats)
        folder_stats = stats
    else:
        folder_stats = folder
    s = json.loads((folder_stats / "summary.json").read_text())
    save_batch_figures(folder, tmp)  # into the report's folder: the batch's own is only read
    from .plot import gamma_hist
    from .protein.io import read_starts

    gamma_hist(read_starts(folder)["start_gamma"]).savefig(tmp / "gamma_hist.png")
    b = s.get("batch", {})
    facts = [["quantity", "value"], ["structure", f"{b.get('pdb')} chain {b.get('chain')}"],
             ["starts", str(s["n_starts"])], ["status", json.dumps(s["status_counts"])],
             ["seed", str(b.get("seed"))], ["magnitude (rad)", f"{b.get('magnitude', 0):.4g}"],
             ["starts needing escapes", f"{100 * s.get('fraction_needing_escapes', 0):.1f} %"]]
    seqs = _csv_rows(folder_stats / "sequences.csv")
    seqs = [["sequence", "count", "percentage"]] + [[r[1], r[2], r[3]] for r in seqs[1:]]
    from .protein.contacts import pretty

    times = _csv_rows(folder_stats / "formation_table.csv")
    times = [times[0]] + [[pretty(r[0])] + [c if c else "N/A" for c in r[1:]] for r in times[1:]]
    tables = [("Sequences (Tables 4.3, 4.4)", seqs), ("Formation times over converged starts", times)]
    figs = [("sequence_bars", tmp / "sequence_bars.png"), ("gamma_hist", tmp / "gamma_hist.png")]
    if (tmp / "profile.png").exists():
        elements = {n: (int(a), int(e)) for n, (a, e) in b.get("elements", {}).items()}
        tables.append((PROFILE_CAPTION + " (mean over converged starts)",
                       _profile_rows(folder / "profile.csv", elements)))
        figs.append(("profile", tmp / "profile.png"))
    if folder_stats is not folder:
        shutil.rmtree(folder_stats)  # read: the report holds its tables, not a copy of the batch
    return f"Batch: {b.get('pdb')} ({folder})", facts, tables, "", figs, None


CSS = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #bbb;padding:3px 8px;"
       "font-size:13px}th{background:#eee}img{max-width:100%;border:1px solid #ddd;margin:.4em 0}")


def build_report(folders: list[str | Path], out: str | Path) -> Path:
    """Write ``out/report.html`` (self-contained) and ``out/report.md`` (+ ``out/figures/``)."""
    from .protein.output import atomic_dir
    from .viewer import player_script

    folders = [Path(f) for f in folders]
    kinds = [folder_kind(f) for f in folders]
    out = Path(out)
    with atomic_dir(out, "report", folders) as tmp:
        figdir = tmp / "figures"
        parts_html, parts_md, players = [], [], 0
        for n, (folder, kind) in enumerate(zip(folders, kinds)):
            tag = f"{n + 1:02d}-{folder.name}"
            make = _fold_section if kind == "fold" else _batch_section
            with reading(folder):  # a damaged file: the folder it is in, not all of them
                title, facts, tables, seq, figs, player = make(folder, figdir, tag)
            h = [f"<h2>{html.escape(title)}</h2>"] + ([player] if player else []) + [_html_table(facts)]
            m = [f"## {title}", "", _md_table(facts), ""]
            if player:
                m += ["(The pathway player is in report.html.)", ""]
                players += 1
            if seq:
                h.append(f"<p><b>Formation sequence:</b> {html.escape(seq)}</p>")
                m += [f"**Formation sequence:** {seq}", ""]
            for caption, rows in tables:
                h += [f"<h3>{html.escape(caption)}</h3>", _html_table(rows)]
                m += [f"### {caption}", "", _md_table(rows), ""]
            for name, png in figs:
                data = base64.b64encode(png.read_bytes()).decode()
                h.append(f'<figure><img alt="{name}" src="data:image/png;base64,{data}"><figcaption>{name}</figcaption></figure>')
                m += [f"![{name}](figures/{tag}/{png.name})", ""]
            parts_html.append("\n".join(h))
            parts_md.append("\n".join(m))
        page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>foldpath report</title>"
                f"<style>{CSS}</style></head><body><h1>foldpath report</h1>\n" + "\n".join(parts_html)
                + (f"<script>{player_script()}</script>" if players else "") + "</body></html>\n")
        (tmp / "report.html").write_text(page)
        (tmp / "report.md").write_text("# foldpath report\n\n" + "\n".join(parts_md))
    return out
