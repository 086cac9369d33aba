"""The package's import graph, drawn from the code: modules in layers, coloured by subpackage.

Usage: python analysis/import_graph.py [--out DIR] [--quick]

Reads every module of vffs_mj with ast (imports inside functions count; ``if TYPE_CHECKING:``
blocks do not), keeps the imports inside the package, and places each module on the layer one
above the highest module it imports (layer 0 imports nothing of the package), so every arrow
points down: the data flows one way. Prints the subpackages' layers and the edges between
subpackages, and writes DIR/import_graph.png (docs/import_graph.png is this picture) and
DIR/import_graph.csv (module,subpackage,layer,imports). --quick skips nothing but is accepted for
the smoke tests (the script takes about a second).
"""

from __future__ import annotations

import argparse
import ast
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "vffs_mj"


def _module(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    files = {_module(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in files.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        deps, todo = set(), [ast.parse(path.read_text())]
        while todo:
            node = todo.pop()
            for child in ast.iter_child_nodes(node):
                if not (isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test)):
                    todo.append(child)
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            for t in targets:
                while t and t not in files:
                    t = t.rpartition(".")[0]
                if t and t != name:
                    deps.add(t)
        graph[name] = deps
    # a package's __init__ that imports its own modules depends on them: it sits above them, and an
    # import of the package from below them closes a cycle through it
    return graph


ORCHESTRATION = {"vffs_mj.sweeps", "vffs_mj.studies"}
"""Top-level modules that run the methods of several subpackages."""
RESULTS = {"vffs_mj.results", "vffs_mj.analytic", "vffs_mj.linearization", "vffs_mj.comparison"}
"""Top-level modules above the screen models: the result classes (they hold a screen's columns),
the equivalent linearization (closed form and general) and the comparison of methods. The rest of
the top level is the foundation every subpackage may import."""


def group(module: str) -> str:
    parts = module.split(".")
    if len(parts) > 1 and (PACKAGE / parts[1]).is_dir():
        return parts[1]
    if module in RESULTS:
        return "results"
    return "sweeps, studies" if module in ORCHESTRATION else "foundation"


def layers(graph) -> dict[str, int]:
    level: dict[str, int] = {}

    def visit(m):
        if m not in level:
            level[m] = 0
            level[m] = 1 + max((visit(d) for d in graph[m]), default=-1)
        return level[m]

    for m in graph:
        visit(m)
    return level


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/import_graph", help="output folder")
    ap.add_argument("--quick", action="store_true", help="accepted for the smoke tests (it is quick)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    graph = import_graph()
    level = layers(graph)
    # the face, the aliases, and the subpackages' docstring-only __init__ files
    skip = {"vffs_mj", "vffs_mj._compat"} | {m for m in graph if (PACKAGE / Path(*m.split(".")[1:]) / "__init__.py").exists()
                                            and m.count(".") == 1 and not graph[m]}
    mods = sorted((m for m in graph if m not in skip), key=lambda m: (level[m], group(m), m))

    between = defaultdict(set)
    for m in mods:
        for d in graph[m]:
            if d not in skip and group(d) != group(m):
                between[group(m)].add(group(d))
    span = defaultdict(list)
    for m in mods:
        span[group(m)].append(level[m])
    print(f"{len(mods)} modules, {sum(len(graph[m]) for m in mods)} imports, layers 0-{max(level[m] for m in mods)}")
    print(f"{'subpackage':<12} {'layers':>8}  imports from")
    for g in sorted(span, key=lambda g: (min(span[g]), g)):
        print(f"{g:<12} {min(span[g]):>3}-{max(span[g]):<4}  {', '.join(sorted(between[g])) or '-'}")

    import csv

    with open(out / "import_graph.csv", "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")  # quoted where a field holds a comma ("sweeps, studies")
        w.writerow(("module", "subpackage", "layer", "imports"))
        for m in mods:
            w.writerow((m, group(m), level[m], " ".join(sorted(d for d in graph[m] if d not in skip))))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_layer = defaultdict(list)
    for m in mods:
        by_layer[level[m]].append(m)
    groups = sorted(span, key=lambda g: (min(span[g]), g))
    colours = {g: plt.get_cmap("tab20")((2 * i) % 20 + (i >= 10)) for i, g in enumerate(groups)}
    pos = {}
    width = max(len(v) for v in by_layer.values())
    for lay, ms in by_layer.items():
        for i, m in enumerate(ms):
            pos[m] = ((i + 0.5) * width / len(ms), lay)
    fig, ax = plt.subplots(figsize=(17, 11), layout="constrained")
    for m in mods:
        for d in graph[m]:
            if d in pos:
                (x0, y0), (x1, y1) = pos[m], pos[d]
                ax.annotate("", (x1, y1 + 0.12), (x0, y0 - 0.12),
                            arrowprops=dict(arrowstyle="->", lw=0.4, alpha=0.25, color=colours[group(m)]))
    for m in mods:
        x, y = pos[m]
        ax.text(x, y, m.removeprefix("vffs_mj."), ha="center", va="center", fontsize=7,
                bbox=dict(boxstyle="round,pad=0.25", fc=colours[group(m)], alpha=0.35, lw=0))
    for g in groups:
        ax.plot([], [], "s", color=colours[g], alpha=0.5, label=g)
    ax.legend(loc="upper left", fontsize=9, ncol=2, title="subpackage")
    ax.set(ylim=(-0.7, max(level[m] for m in mods) + 0.7), xlim=(-0.5, width + 0.5),
           ylabel="layer (a module imports only modules below it)",
           title="vffs_mj's import graph, drawn from the code (analysis/import_graph.py): arrows point down")
    ax.set_xticks([])
    fig.savefig(out / "import_graph.png", dpi=110)
    print(f"wrote {out / 'import_graph.png'} and import_graph.csv")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
