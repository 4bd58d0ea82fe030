"""The env docstrings' tables list what the envs take and give."""

import inspect
import re

import pytest

from macpherson_gym.envs import McPhersonEnv, QuarterCarEnv
from macpherson_gym.envs.suspension_env import SuspensionEnv
from macpherson_gym.rewards import TERMS


def _table_column(doc: str, section: str) -> list[str]:
    """First-column entries (without backticks) of the table under ``## section``."""
    body = doc.split(f"## {section}\n", 1)[1].split("\n    ## ", 1)[0]
    rows = [line.strip() for line in body.splitlines() if line.strip().startswith("|")]
    return [re.sub(r"[`\s]", "", row.split("|")[1]) for row in rows[2:]]


def test_arguments_table_lists_every_option():
    options = [
        name
        for name, p in inspect.signature(SuspensionEnv.__init__).parameters.items()
        if p.kind is p.KEYWORD_ONLY
    ]
    assert _table_column(QuarterCarEnv.__doc__, "Arguments") == options


@pytest.mark.parametrize("env_class", [QuarterCarEnv, McPhersonEnv])
def test_rewards_table_lists_every_reward_term(env_class):
    assert _table_column(env_class.__doc__, "Rewards") == [*TERMS, "failure"]


def test_the_env_classes_are_reachable_right_after_import():
    import subprocess
    import sys

    code = "import macpherson_gym; print(macpherson_gym.envs.QuarterCarEnv.__name__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "QuarterCarEnv"
