"""The library's layers import only what they may."""

import ast
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
STDLIB = set(sys.stdlib_module_names)


def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            yield node.module.split(".")[0]


def test_models_and_roads_import_only_numpy():
    files = list((ROOT / "macpherson_gym" / "models").glob("*.py"))
    files += sorted((ROOT / "macpherson_gym").glob("road*.py"))
    for path in files:
        third_party = {m for m in _imports(path) if m not in STDLIB}
        assert third_party <= {"numpy", "numba"}, (path.name, third_party)


def test_library_never_imports_training_stack():
    code = (
        "import sys, gymnasium as gym, macpherson_gym, macpherson_gym.metrics;"
        "[gym.make(i) for i in macpherson_gym._ENVS];"
        "bad = {'torch', 'stable_baselines3', 'agents', 'macpherson_gym.agents', 'train',"
        " 'benchmarks'} & set(sys.modules);"
        "print(sorted(bad)); sys.exit(1 if bad else 0)"
    )
    # from another directory, so that nothing is imported from it; yet the package under test
    import macpherson_gym

    package_dir = str(pathlib.Path(macpherson_gym.__file__).resolve().parents[1])
    path = os.pathsep.join(filter(None, [package_dir, os.environ.get("PYTHONPATH")]))
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/",
                         env={**os.environ, "PYTHONPATH": path})  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr


def test_the_core_never_imports_the_baselines():
    """``macpherson_gym.agents`` builds on the core; no core module imports it back."""
    package = ROOT / "macpherson_gym"
    for path in package.rglob("*.py"):
        if (package / "agents") in path.parents:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:  # resolve a relative import against the module's package
                    parts = path.relative_to(ROOT).with_suffix("").parts[: -node.level]
                    base = ".".join([*parts, base] if base else parts)
                names = [base] + [f"{base}.{a.name}" for a in node.names]
            else:
                continue
            bad = [
                n
                for n in names
                if n == "macpherson_gym.agents" or n.startswith("macpherson_gym.agents.")
            ]
            assert not bad, (path.relative_to(ROOT), bad)
