"""The env docstrings' tables list what the envs take and give."""

import re

import pytest

from macpherson_gym.envs import McPhersonEnv, QuarterCarEnv
from macpherson_gym.envs.suspension_env import SuspensionEnv
from macpherson_gym.rewards import ACTION, TERM_TABLE, TERMS


def _table_rows(doc: str, section: str) -> list[list[str]]:
    """Cells (stripped) of the rows of the Markdown table under ``## section``."""
    body = doc.split(f"## {section}\n", 1)[1].split("\n    ## ", 1)[0]
    rows = [line.strip() for line in body.splitlines() if line.strip().startswith("|")]
    return [[cell.strip() for cell in row.split("|")[1:-1]] for row in rows[2:]]


def _table_column(doc: str, section: str) -> list[str]:
    """First-column entries (without backticks) of the table under ``## section``."""
    return [re.sub(r"[`\s]", "", row[0]) for row in _table_rows(doc, section)]


def test_arguments_table_lists_every_option():
    options = [*SuspensionEnv.option_names(), "config"]
    assert _table_column(QuarterCarEnv.__doc__, "Arguments") == options


@pytest.mark.parametrize("env_class", [QuarterCarEnv, McPhersonEnv])
def test_rewards_table_lists_every_reward_term(env_class):
    assert _table_column(env_class.__doc__, "Rewards") == [*TERMS, "failure"]


@pytest.mark.parametrize("env_class", [QuarterCarEnv, McPhersonEnv])
def test_rewards_table_says_what_the_term_table_and_the_default_weights_say(env_class):
    rows = _table_rows(env_class.__doc__, "Rewards")
    for term, (_, quantity, weight) in zip(TERM_TABLE, rows, strict=False):
        assert quantity.startswith(term.quantity), (term.name, quantity)
        assert float(weight) == getattr(env_class.default_weights, term.name), term.name
    assert float(rows[-1][2]) == env_class.default_weights.failure


def test_the_rewards_module_table_lists_the_terms_and_their_scales():
    import macpherson_gym.rewards as rewards

    lines = [line.split() for line in rewards.__doc__.splitlines() if line.startswith("``")]
    assert [line[0].strip("`") for line in lines] == [*TERMS, "failure"]
    for term, line in zip(TERM_TABLE, lines, strict=False):
        text = " ".join(line)
        if isinstance(term.scale, str):  # a parameter, in words: "static tyre load"
            assert text.endswith(" ".join(term.scale.split("_")[:-1])), text
        elif term.signal != ACTION:  # a constant and its unit: "0.01 m"
            assert line[-2] == f"{term.scale:g}", text


def test_the_env_classes_are_reachable_right_after_import():
    import subprocess
    import sys

    code = "import macpherson_gym; print(macpherson_gym.envs.QuarterCarEnv.__name__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "QuarterCarEnv"
