"""The package's shape: no import cycles among kinegen's modules (function-level imports count) and
robot-kind dispatch in the kind registry alone (architecture issue #15)."""
from __future__ import annotations

import ast
import re
from pathlib import Path

import kinegen

ROOT = Path(kinegen.__file__).resolve().parent
REGISTRY = {"kind.py"}  # the one module that may look at a model's kind


def modules() -> dict[str, Path]:
    out = {}
    for f in ROOT.rglob("*.py"):
        parts = f.relative_to(ROOT.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def imports(name: str, path: Path, known: dict) -> set[str]:
    """Modules of kinegen that ``name`` imports anywhere in its file (the package face of its own
    parents excluded: a submodule importing ``from .. import x`` is not a cycle)."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = package
            for _ in range(max(node.level - 1, 0)):
                base = base.rsplit(".", 1)[0]
            target = (f"{base}.{node.module}" if node.module else base) if node.level else (node.module or "")
            found |= {t for t in [target] + [f"{target}.{a.name}" for a in node.names] if t in known}
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name in known}
    return {t for t in found if t != name and not name.startswith(t + ".")}


def test_no_import_cycles():
    known = modules()
    graph = {m: imports(m, f, known) for m, f in known.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:  # depth-first search; a grey node met again closes a cycle
        state[m] = 1
        stack.append(m)
        for t in sorted(graph[m]):
            if state.get(t) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(t):] + [t]))
            if t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


DISPATCH = re.compile(r"""(\.kind|\bkind)\s*(==|!=|\bin\b|\bnot in\b)\s*[("']|isinstance\([^)]*(Platform|PlanarParallel)\b""")


def test_robot_kind_dispatch_only_in_the_registry():
    sites = []
    for f in ROOT.rglob("*.py"):
        if f.relative_to(ROOT).as_posix() in REGISTRY:
            continue
        for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("#")[0]
            if DISPATCH.search(code) and '"R"' not in code and "'R'" not in code and "POSITIONAL" not in code:
                sites.append(f"{f.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not sites, "robot-kind dispatch outside kinegen/kind.py:\n" + "\n".join(sites)
