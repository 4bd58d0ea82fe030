"""The compiled kernels: cached across processes, and every one in a guarded kernel file."""

import json
import os
import pathlib
import subprocess
import sys

from macpherson_gym.models import kernel_support

PACKAGE = pathlib.Path(kernel_support.__file__).resolve().parents[1]
FRESH_PROCESS = """
import json, gymnasium as gym, numpy as np, macpherson_gym
from macpherson_gym.envs import step_kernel
from macpherson_gym.models import model_kernel
for env_id in macpherson_gym._ENVS:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(np.zeros(1, np.float32))
used = (step_kernel.step_serial, model_kernel._pose_loop)
print(json.dumps({d.__name__: [sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values())]
                  for d in used}))
"""


def _fresh_process_stats():
    # run from another directory, yet import the package this process imported (installed or not)
    path = os.pathsep.join(filter(None, [str(PACKAGE.parent), os.environ.get("PYTHONPATH")]))
    res = subprocess.run([sys.executable, "-c", FRESH_PROCESS], capture_output=True, text=True,
                         cwd="/", check=True, env={**os.environ, "PYTHONPATH": path})  # fmt: skip
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_compiled_kernels_are_loaded_from_the_cache_in_a_new_process():
    _fresh_process_stats()  # compiles and writes the cache if this checkout has none yet
    stats = _fresh_process_stats()
    for name, (hits, misses) in stats.items():
        assert hits >= 1 and misses == 0, (name, hits, misses)


def test_every_compiled_function_lives_in_a_guarded_kernel_file():
    """numba's cache misses edits in *other* files; the guard covers the kernel files only."""
    compiled = {
        path.resolve()
        for path in PACKAGE.rglob("*.py")
        if "@jit" in path.read_text() or "numba.njit" in path.read_text()
    }
    compiled.discard(pathlib.Path(kernel_support.__file__).resolve())  # defines jit, in the list
    assert compiled and compiled <= set(kernel_support.KERNEL_FILES), compiled


def test_cache_guard_touches_nothing_when_no_kernel_changed():
    kernel_support.guard_cache()
    stamps = [path.stat().st_mtime_ns for path in kernel_support.KERNEL_FILES]
    assert kernel_support.guard_cache() is False
    assert stamps == [path.stat().st_mtime_ns for path in kernel_support.KERNEL_FILES]
