"""The house's layering, read off the source: module-level imports only (imports inside functions
are the deliberate lazy edges, e.g. the CLI loading a command's module on use)."""

import ast
import subprocess
import sys
from pathlib import Path

PKG = Path(__file__).resolve().parents[2] / "foldpath"


def _module(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _graph() -> dict:
    graph = {}
    for path in PKG.rglob("*.py"):
        mod = _module(path)
        pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
        deps = set()
        for node in ast.parse(path.read_text()).body:  # module level only
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.split(".")
                    base = base[: len(base) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                names = [f"{target}.{a.name}" for a in node.names]
                # `from . import x` depends on x, not on the package it sits in
                cands = names if node.module is None else [target] + names
                deps |= {t for t in cands if t.startswith("foldpath")}
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name.startswith("foldpath")}
        graph[mod] = deps
    mods = set(graph)
    return {m: {d for d in ds if d in mods and d != m} for m, ds in graph.items()}


def _assert_acyclic(graph: dict) -> None:
    state = {}

    def visit(m, stack):
        state[m] = 1
        for d in graph[m]:
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " → ".join(stack + [m, d]))
            if not state.get(d):
                visit(d, stack + [m])
        state[m] = 2

    for m in sorted(graph):
        if not state.get(m):
            visit(m, [])


def test_no_import_cycle_at_module_level():
    graph = _graph()
    # the reader sees real edges (so the test can fail)
    assert "foldpath.core.integrate" in graph["foldpath.protein.fold"]
    assert "foldpath.core._kinematics" in graph["foldpath.core.geometry"]
    _assert_acyclic(graph)


def test_imports_point_down():
    graph = _graph()
    for m, deps in graph.items():
        if m.startswith("foldpath.core"):
            assert all(d.startswith("foldpath.core") for d in deps), (m, deps)
        if m.startswith(("foldpath.protein", "foldpath.robotics")):
            above = {d for d in deps if d.startswith(("foldpath.plot", "foldpath.cli", "foldpath.report",
                                                      "foldpath.comparison", "foldpath.api"))}
            assert not above, (m, above)
        if m.startswith("foldpath.robotics"):
            assert not any(d.startswith("foldpath.protein") for d in deps), (m, deps)


def test_light_imports():
    code = ("import sys, foldpath.protein, foldpath.robotics;"
            "print([m for m in ('matplotlib', 'foldpath.plot', 'foldpath.cli', 'pandas') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def _all_imports(path: Path) -> set:
    """Every foldpath module a file imports, at any depth (lazy imports inside functions too)."""
    mod = _module(path)
    pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = pkg.split(".")
            base = base[: len(base) - (node.level - 1)]
            target = ".".join(base + ([node.module] if node.module else []))
            out |= {target} if node.module else {f"{target}.{a.name}" for a in node.names}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("foldpath"):
            out.add(node.module)
    return out


def test_cli_commands_never_import_the_cli_root():
    cli = PKG / "cli"
    commands = [p for p in cli.glob("*.py") if p.name not in ("__init__.py", "__main__.py")]
    assert {p.stem for p in commands} >= {"options", "fold", "batch", "compare", "robots"}
    for p in commands:
        assert "foldpath.cli" not in _all_imports(p), p.name
        if p.stem != "options":  # a command takes shared helpers from options, not from another command
            assert not {d for d in _all_imports(p) if d.startswith("foldpath.cli.")} - {"foldpath.cli.options"}, p.name


def _full_graph() -> dict:
    mods = {_module(p): p for p in PKG.rglob("*.py")}

    def owner(d):  # foldpath.protein.fold.FoldParams → foldpath.protein.fold
        while d and d not in mods:
            d = d.rsplit(".", 1)[0] if "." in d else ""
        return d

    return {m: {owner(d) for d in _all_imports(p)} - {"", m, "foldpath"} for m, p in mods.items()}


def test_no_import_cycle_at_any_depth():
    """Lazy imports inside functions included (the package root's lazy re-exports aside)."""
    graph = _full_graph()
    assert "foldpath.plot" in graph["foldpath.cli.fold"]  # lazy edges are seen
    _assert_acyclic(graph)


def test_protein_and_robotics_never_reach_up_even_lazily():
    graph = _full_graph()
    up = ("foldpath.plot", "foldpath.cli", "foldpath.report", "foldpath.comparison", "foldpath.api")
    for m, deps in graph.items():
        if m.startswith(("foldpath.protein", "foldpath.robotics", "foldpath.core")):
            assert not {d for d in deps if d.startswith(up)}, (m, deps)


def test_every_figure_is_drawn_in_plot():
    """Only foldpath/plot.py imports matplotlib (at any depth); the layers below get their
    figures through hooks the CLI and the API pass."""
    for path in PKG.rglob("*.py"):
        names = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                names.add(node.module or "")
        if any(n.startswith("matplotlib") for n in names):
            assert path.name == "plot.py" and path.parent == PKG, path


def test_no_long_function_and_no_kernel_with_a_wall_of_parameters():
    """No function past 120 lines; no numba kernel (``@jit``, ``@piece``, ``numba.njit``) with
    more than 15 parameters: parameters travel as the named records of core/_records.py."""
    long, wide, kernels = [], [], 0
    for path in PKG.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.FunctionDef):
                continue
            if node.end_lineno - node.lineno + 1 > 120:
                long.append(f"{path.name}:{node.name}")
            names = {ast.unparse(d).split("(")[0] for d in node.decorator_list}
            if names & {"jit", "piece", "numba.njit"}:
                kernels += 1
                if len(node.args.args) > 15:
                    wide.append(f"{path.name}:{node.name}")
    assert kernels > 40 and not long and not wide, (kernels, long, wide)
