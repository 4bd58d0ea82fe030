"""``kernel_support.guard_cache``: a change to a kernel that another file's cached kernel inlines
recompiles that kernel (numba alone keeps it: it checks only the entry point's own file)."""

import os
import pathlib
import subprocess
import sys
import textwrap

import macpherson_gym

PACKAGE_ROOT = str(pathlib.Path(macpherson_gym.__file__).resolve().parents[1])

CALLEE = """
from macpherson_gym.models.kernel_support import jit


@jit(inline=True)
def value():
    return {value}
"""
ENTRY = """
from macpherson_gym.models.kernel_support import jit
from callee_kernel import value


@jit
def entry():
    return value()
"""
RUN = """
import pathlib, sys
from macpherson_gym.models.kernel_support import guard_cache

here = pathlib.Path.cwd()
guard_cache((here / "callee_kernel.py", here / "entry_kernel.py"), here / "stamp.sha1")
from entry_kernel import entry

print(entry())
"""


def _run(folder: pathlib.Path) -> str:
    path = os.pathsep.join([str(folder), PACKAGE_ROOT])
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    res = subprocess.run(
        [sys.executable, "-c", RUN],
        cwd=folder,
        capture_output=True,
        text=True,
        env={**env, "PYTHONPATH": path},
        check=True,
    )
    return res.stdout.strip()


def test_a_changed_inlined_callee_recompiles_the_cached_entry_point(tmp_path):
    (tmp_path / "entry_kernel.py").write_text(textwrap.dedent(ENTRY))
    (tmp_path / "callee_kernel.py").write_text(CALLEE.format(value="1.0"))
    assert _run(tmp_path) == "1.0"
    assert list((tmp_path / "__pycache__").glob("entry_kernel.entry-*.nbi"))  # cached
    assert _run(tmp_path) == "1.0"  # from the cache
    (tmp_path / "callee_kernel.py").write_text(CALLEE.format(value="2.0"))
    assert _run(tmp_path) == "2.0"  # not the stale 1.0 of the cached entry point
