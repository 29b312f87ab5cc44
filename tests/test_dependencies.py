"""Every package kviewer imports is one it declares: a fresh ``pip install kviewer`` (with
the extra of its front end) has all it needs."""

import ast
import importlib.metadata
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "kviewer"


def normalise(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def declared() -> dict[str, set[str]]:
    """The distributions named in pyproject.toml: "base" and each extra."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    groups = {"base": project["dependencies"], **project["optional-dependencies"]}
    name = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
    return {g: {normalise(name.match(r).group()) for r in reqs} for g, reqs in groups.items()}


def imported_names(path: Path) -> set[str]:
    """Top-level names of the absolute imports in one file, lazy ones included."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names - set(sys.stdlib_module_names) - {"kviewer", "__future__"}


def extra_of(path: Path) -> str:
    """The extra a module may draw on beside the base dependencies."""
    part = path.relative_to(PACKAGE).parts[0]
    return {"web": "web", "notebook.py": "notebook"}.get(part, "base")


def test_every_third_party_import_is_a_declared_dependency():
    groups = declared()
    distributions = importlib.metadata.packages_distributions()
    missing = []
    for path in sorted(PACKAGE.rglob("*.py")):
        allowed = groups["base"] | groups[extra_of(path)]
        for name in sorted(imported_names(path)):
            provided_by = {normalise(d) for d in distributions.get(name, [name])}
            if not provided_by & allowed:
                missing.append(f"{path.relative_to(ROOT)}: {name} ({', '.join(provided_by)})")
    assert not missing, "imported but not declared:\n" + "\n".join(missing)


def test_the_scan_sees_the_imports_of_a_module():
    names = imported_names(PACKAGE / "web" / "front.py")
    assert {"aiohttp", "msgpack"} <= names and "os" not in names
