"""The package's shape (issue 19): no import circle between the Python modules (every import,
module-level or inside a function, counts), and no call circle between the C core's units
(read from the symbols each object file defines and needs)."""
import ast
import re
import subprocess
from pathlib import Path

import pytest

import squeal_model

PKG = Path(squeal_model.__file__).resolve().parent


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _python_graph() -> dict:
    modules = {_module_name(p): p for p in PKG.rglob("*.py") if "__pycache__" not in p.parts}
    graph = {m: set() for m in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets = []
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[:len(base) - (node.level - 1)]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                targets.append(mod)
                targets += [f"{mod}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                targets += [a.name for a in node.names]
            for t in targets:
                if t in modules and t != name and not (path.name == "__init__.py" and t.startswith(name + ".")):
                    graph[name].add(t)
    return graph


def _cycles(graph: dict) -> list:
    """Every strongly connected component of more than one node (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_circle_in_the_package():
    graph = _python_graph()
    assert len(graph) > 20  # the walk saw the package
    assert _cycles(graph) == []


def test_the_cycle_finder_finds_a_circle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
def _c_units(tmp_path):
    core = PKG / "core"
    gen = tmp_path / "gen"
    gen.mkdir()
    from squeal_model.variables import MODELS, c_header
    for m in MODELS.values():
        (gen / f"{m.c_prefix}_vars.h").write_text(c_header(m))
    units = {}
    for src in sorted(core.rglob("*.c")):
        obj = tmp_path / (src.stem + ".o")
        inc = sorted({str(p.parent) for p in core.rglob("*.h")})
        cmd = ["gcc", "-std=gnu11", "-O1", "-c", str(src), "-o", str(obj), f"-I{gen}"] + [f"-I{d}" for d in inc]
        subprocess.run(cmd, check=True, capture_output=True, text=True)
        nm = subprocess.run(["nm", str(obj)], check=True, capture_output=True, text=True).stdout
        defined = {ln.split()[-1] for ln in nm.splitlines() if ln.split()[-2:-1] and ln.split()[-2] in "TDRB"}
        needed = {ln.split()[-1] for ln in nm.splitlines() if ln.split()[0] == "U"}
        units[src.stem] = (defined, needed)
    return units


def _include_edges() -> dict:
    """unit -> the other units whose own header (X.h of X.c) the unit's .c file includes directly."""
    core = PKG / "core"
    units = {src.stem for src in core.rglob("*.c")}
    out = {}
    for src in core.rglob("*.c"):
        heads = re.findall(r'^\s*#\s*include\s+"([^"]+)\.h"', src.read_text(), re.M)
        out[src.stem] = {h for h in heads if h in units and h != src.stem}
    return out


def test_no_call_circle_between_the_c_units(tmp_path):
    """A unit depends on another when it calls a function the other defines (nm) or includes the other's
    own header (sq_hermite.c including sq_step.h while sq_step.c calls into sq_hermite.c was a circle):
    no circle either way."""
    units = _c_units(tmp_path)
    owner = {sym: u for u, (defined, _) in units.items() for sym in defined}
    graph = {u: {owner[s] for s in needed if s in owner and owner[s] != u} for u, (_, needed) in units.items()}
    if not any(graph.values()):
        pytest.fail("no dependency between the core's units was found: the check reads nothing")
    includes = _include_edges()
    assert includes["sq_step"] >= {"sq_expm"}   # the include reader reads
    assert _cycles({u: graph[u] | includes.get(u, set()) for u in graph}) == []


def test_every_subpackage_is_installed():
    """pyproject.toml lists the packages a plain install carries: every package of the tree."""
    import tomllib
    root = PKG.parent
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {_module_name(p) for p in PKG.rglob("__init__.py") if "__pycache__" not in p.parts}
    assert found <= listed, sorted(found - listed)


def test_the_core_folders_include_only_downwards():
    """common/ includes nothing of wheel/ or bogie/; wheel/ and bogie/ nothing of each other."""
    import re
    core = PKG / "core"
    where = {p.name: p.parent.name for p in core.rglob("*.h")}
    allowed = {"common": {"common"}, "wheel": {"common", "wheel"}, "bogie": {"common", "bogie"}}
    seen = 0
    for src in core.rglob("*.[ch]"):
        for inc in re.findall(r'#include "([^"]+)"', src.read_text()):
            if inc in where:
                seen += 1
                assert where[inc] in allowed[src.parent.name], (src.name, inc)
    assert seen > 20


def test_every_document_the_project_cites_is_in_the_repository():
    """Issue 30: three files cited "spec section" numbers of a document that is not here. Every relative
    Markdown link of README.md and docs/ resolves, and no file cites the spec's sections (docs/model.md
    has the equations and the paper's tables, under the same numbers)."""
    root = PKG.parent
    texts = [root / "README.md", *sorted((root / "docs").glob("*.md"))]
    broken, read = [], 0
    for md in texts:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", md.read_text()):
            if "://" in target or target.startswith("mailto:"):
                continue
            read += 1
            if not (md.parent / target).exists():
                broken.append(f"{md.relative_to(root)} -> {target}")
    assert broken == [] and read >= 20
    cited = [str(p.relative_to(root)) for p in [*root.glob("squeal_model/**/*.py"), *root.glob("docs/*.md"),
                                                 *root.glob("tests/*.py"), root / "README.md"]
             if re.search(r"spec section|the spec's", p.read_text()) and p.name != "test_layout.py"]
    assert cited == []
