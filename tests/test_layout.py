"""The package's shape: configs compose without the heavy libraries, no kind strings
outside sfx.objects, no import cycles, no private names imported across modules."""

import ast
import re
import subprocess
import sys
from pathlib import Path

SFX = Path(__file__).resolve().parents[1] / "sfx"


def test_configs_compose_without_ompl_pybullet_numba():
    code = ("import sys; from sfx.config import compose; compose(['scenario=hook']); "
            "import sfx.run; print(sorted(m for m in ('ompl', 'pybullet', 'numba', 'pandas', "
            "'scipy', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_no_kind_strings_outside_objects():
    hits = [f"{p}:{i}" for p in SFX.rglob("*.py") if "objects" not in p.parts
            for i, line in enumerate(p.read_text().splitlines(), 1) if re.search(r"\.kind\b", line)]
    assert hits == []


def _module(path: Path) -> str:
    rel = path.relative_to(SFX.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path):
    """(module, names, is_type_checking) of every ``from sfx... import`` and ``import sfx...``."""
    tree = ast.parse(path.read_text())
    guarded = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            guarded |= {id(n) for n in ast.walk(node)}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("sfx"):
            yield node.module, [a.name for a in node.names], id(node) in guarded
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("sfx"):
                    yield a.name, [], id(node) in guarded


def test_no_private_names_imported_across_modules():
    bad = [f"{_module(p)}: from {mod} import {n}" for p in SFX.rglob("*.py")
           for mod, names, _ in _imports(p) for n in names
           if n.startswith("_") and not n.endswith("__")]
    assert bad == []


def test_no_import_cycles():
    mods = {_module(p): p for p in SFX.rglob("*.py")}
    graph = {m: set() for m in mods}
    for m, p in mods.items():
        for mod, names, guarded in _imports(p):
            if guarded:
                continue
            targets = [f"{mod}.{n}" for n in names if f"{mod}.{n}" in mods] or [mod]
            graph[m] |= {t for t in targets if t in mods and t != m}
    seen, stack, cycles = set(), [], []

    def visit(m):
        if m in stack:
            cycles.append(stack[stack.index(m):] + [m])
            return
        if m in seen:
            return
        seen.add(m)
        stack.append(m)
        for t in sorted(graph[m]):
            visit(t)
        stack.pop()

    for m in sorted(graph):
        visit(m)
    assert cycles == []
