"""ruff (lint) over the package, tests, benchmarks and examples: lint that blocks."""

from __future__ import annotations

import shutil
import subprocess
import sys

from conftest import REPO


def test_ruff_clean():
    ruff = shutil.which("ruff") or str(REPO / ".venv" / "bin" / "ruff")
    r = subprocess.run(
        [ruff, "check", "motorsel", "tests", "benchmarks", "examples"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert sys.version_info >= (3, 11)


def _import_graph() -> dict[str, set[str]]:
    """motorsel's modules and the motorsel modules each imports, lazy imports (inside
    functions) included, `if TYPE_CHECKING:` blocks left out."""
    import ast

    root = REPO / "motorsel"
    mods = {}
    for p in root.rglob("*.py"):
        name = ".".join(p.relative_to(REPO).with_suffix("").parts)
        mods[name.removesuffix(".__init__")] = p
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for m, p in mods.items():
        tree = ast.parse(p.read_text())
        typing_only = {id(x) for n in ast.walk(tree)
                       if isinstance(n, ast.If) and "TYPE_CHECKING" in ast.unparse(n.test)
                       for b in n.body for x in ast.walk(b)}  # fmt: skip
        package = m if p.name == "__init__.py" else m.rsplit(".", 1)[0]
        for node in ast.walk(tree):
            if id(node) in typing_only or not isinstance(node, ast.ImportFrom):
                continue
            base = package.split(".")[: len(package.split(".")) - node.level + 1]
            mod = ".".join(base + [node.module] if node.module else base) if node.level else (
                node.module or "")  # fmt: skip
            subs = {f"{mod}.{a.name}" for a in node.names} & mods.keys()
            graph[m] |= subs | ({mod} if mod in mods and len(subs) < len(node.names) else set())
        graph[m].discard(m)
    return graph


def test_no_import_circle():
    """No module of motorsel imports, even lazily, one that imports it back (the layers of the
    README's Development section: the task parser does not reach the search, the search's
    dynamics does not reach its strategy, the catalogue does not reach the task package)."""
    graph = _import_graph()
    assert "motorsel.search.coupled" in graph and graph["motorsel.search.coupled"]

    def reaches(a: str, b: str) -> bool:
        seen, todo = set(), [a]
        while todo:
            x = todo.pop()
            if x == b:
                return True
            if x not in seen:
                seen.add(x)
                todo.extend(graph[x])
        return False

    circles = sorted((a, b) for a in graph for b in graph[a] if reaches(b, a))
    assert not circles, circles
