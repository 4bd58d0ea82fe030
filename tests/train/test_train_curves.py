"""Learning curves from run folders' evaluation logs, against passive and LQR."""

import gymnasium as gym
import numpy as np
import yaml

from macpherson_gym import agents
from train import curves

EVAL_SEEDS = [2_000_000, 2_000_001]


def _fake_run(root, name, algo, seed, costs):
    run = root / name
    (run / "eval").mkdir(parents=True)
    config = {"env_id": "macpherson_gym/QuarterCar-v0", "algo": algo, "seed": seed,
              "env_kwargs": {"duration_s": 0.5}, "eval_seeds": EVAL_SEEDS,
              "hyperparams": {}}  # fmt: skip
    (run / "config.yml").write_text(yaml.safe_dump(config))
    steps = 1000 * np.arange(1, len(costs) + 1)
    results = -50.0 * np.repeat(np.asarray(costs)[:, None], 2, axis=1)  # 50-step episodes
    np.savez(run / "eval" / "evaluations", timesteps=steps, results=results,
             ep_lengths=np.full_like(results, 50))  # fmt: skip


def test_curves_and_table(tmp_path):
    _fake_run(tmp_path / "runs", "a", "ppo", 0, [2.0, 1.0, 0.5])
    _fake_run(tmp_path / "runs", "b", "ppo", 1, [3.0, 1.5, 0.7, 0.6])
    _fake_run(tmp_path / "runs", "c", "sac", 0, [1.0, 0.9])
    out = tmp_path / "results"
    text = curves.main(["--runs", str(tmp_path / "runs"), "--out", str(out)])
    assert (out / "curves.png").stat().st_size > 10_000
    assert (out / "curves.md").read_text() == text
    rows = {line.split(" | ")[2]: line for line in text.splitlines() if "QuarterCar" in line}
    assert set(rows) == {"passive", "lqr", "ppo", "sac"}
    assert "| ppo | 2 | 3000/4000 | 0.5500 ± 0.0500 |" in rows["ppo"]
    t, mean, lo, hi = curves.spread(curves.collect([tmp_path / "runs" / n for n in "ab"])[
        ("macpherson_gym/QuarterCar-v0", '{"duration_s": 0.5}', "[]")])  # fmt: skip
    np.testing.assert_allclose(t, [1000, 2000, 3000])
    np.testing.assert_allclose(mean, [2.5, 1.25, 0.6])
    np.testing.assert_allclose(lo, [2.0, 1.0, 0.5])
    np.testing.assert_allclose(hi, [3.0, 1.5, 0.7])
    # the passive and LQR levels: each episode's mean -reward per step, recomputed here by
    # stepping the env (no train.envs), averaged over the evaluation episodes
    level = {name: _cost(name) for name in ("passive", "lqr")}
    for name, line in rows.items():
        cells = [c.strip() for c in line.strip("|").split("|")]
        final = {**level, "ppo": 0.55, "sac": 0.9}[name]  # mean of the last costs: 0.5, 0.6
        if name in level:
            # the table prints 4 decimals: +-5e-5
            assert abs(float(cells[5]) - level[name]) <= 5e-5, (name, cells[5], level[name])
        # ratios of unrounded values printed to 3 decimals: +-5e-4 (and an ulp of the quotient)
        assert abs(float(cells[7]) - final / level["lqr"]) <= 5e-4 + 1e-12, (name, cells)
        assert abs(float(cells[8]) - final / level["passive"]) <= 5e-4 + 1e-12, (name, cells)


def _cost(name):
    """Mean over :data:`EVAL_SEEDS` of an episode's mean ``-reward`` per step."""
    env = gym.make("macpherson_gym/QuarterCar-v0", duration_s=0.5)
    costs = []
    for seed in EVAL_SEEDS:
        obs, _ = env.reset(seed=seed)
        agent = agents.make(name, env)
        rewards, done = [], False
        while not done:
            action, _ = agent.predict(obs)
            obs, reward, term, trunc, _ = env.step(action)
            rewards.append(reward)
            done = term or trunc
        assert len(rewards) == 50
        costs.append(-np.mean(rewards))
    return float(np.mean(costs))
