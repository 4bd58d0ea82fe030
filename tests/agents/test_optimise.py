"""Optimised passive and LQR beat default passive on the suite's cost."""

import numpy as np
import pytest

from macpherson_gym import agents
from macpherson_gym.agents.optimise import optimise_passive
from macpherson_gym.evaluation import SUITE, evaluate
from macpherson_gym.scoring import suite_summary

SCENARIOS = [s for s in SUITE if s.name in ("ISO-A@10", "ISO-C@20", "ISO-D@30", "bump-5cm@10")]


@pytest.mark.slow
def test_lqr_and_optimised_passive_beat_default_passive(env_id, capsys):
    opt = optimise_passive(env_id, episodes=2, duration_s=5.0, max_evaluations=12)
    assert opt.cost <= opt.nominal_cost
    results = {
        "passive": evaluate(None, env_id, scenarios=SCENARIOS, n_seeds=1),
        "passive_opt": evaluate(None, env_id, env_kwargs={"params": opt.params},
                                scenarios=SCENARIOS, n_seeds=1),
        "lqr": evaluate(None, env_id, policy_factory=lambda e: agents.make("lqr", e),
                        scenarios=SCENARIOS, n_seeds=1),
    }  # fmt: skip
    rows = suite_summary(results, ["cost"])
    suite = {r["controller"]: r["cost_ratio"] for r in rows if r["scenario"] == "suite"}
    assert suite["lqr"] < 1.0 and suite["passive_opt"] < 1.0
    with capsys.disabled():  # reported, not asserted
        print(
            f"\n{env_id}: suite cost / passive: LQR {suite['lqr']:.3f}, optimised passive "
            f"{suite['passive_opt']:.3f} (ks x{opt.ks_factor:.2f}, cs x{opt.cs_factor:.2f})"
        )


def test_optimised_params_are_the_envs_type_and_valid():
    opt = optimise_passive("macpherson_gym/QuarterCar-v0", episodes=1, duration_s=1.0,
                           max_evaluations=3)  # fmt: skip
    assert type(opt.params).__name__ == "QuarterCarParams"
    assert 0.25 <= opt.ks_factor <= 4.0 and 0.25 <= opt.cs_factor <= 4.0
    assert np.isfinite(opt.cost)
