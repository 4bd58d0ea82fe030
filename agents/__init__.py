"""The baselines of the design's top-level ``agents/`` folder, for code run from a clone.

The code lives in :mod:`macpherson_gym.agents` (so that ``pip install macpherson-gym`` ships
it with its policies); this folder is not installed. ``import agents`` here gives that very
module object, and ``agents.<sub>`` its very submodules: one module under two names, never
the same code imported twice. New code should import ``macpherson_gym.agents``.
"""

import importlib
import pkgutil
import sys

from macpherson_gym import agents as _agents

for _sub in pkgutil.iter_modules(_agents.__path__):
    sys.modules[f"{__name__}.{_sub.name}"] = importlib.import_module(
        f"{_agents.__name__}.{_sub.name}"
    )
sys.modules[__name__] = _agents
