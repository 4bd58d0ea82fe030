"""Learning curves of the training runs against the passive and LQR levels.

``python -m train.curves [RUN_DIR ...] [--runs runs] [--out results/training]`` reads every run
folder's evaluation log (``eval/evaluations.npz``: the fixed evaluation episodes of
:mod:`train.envs`, also while a run is still going), groups the runs by env id and env options,
and draws the cost (mean ``-reward`` per step over the episodes) against timesteps for PPO and
SAC: the mean over seeds and its min-max spread. Passive and LQR (and preview LQR with
``preview``) are evaluated with :func:`macpherson_gym.agents.make` on the same episodes. Writes
``curves.png`` and ``curves.md`` (the table of final costs) to ``--out``. Run folders are read
as data (:mod:`train.runs`: ``config.yml`` and ``eval/evaluations.npz`` only); an error is one
``error:`` line.
"""

from __future__ import annotations

import argparse
import json
import pathlib
from collections import defaultdict
from typing import Any

import numpy as np

from train.callbacks import read_evaluations
from train.envs import baseline_levels, measure_wrappers, run_wrappers
from train.runs import fail, read_run

__all__ = ["Curve", "collect", "draw", "table", "main"]

COLORS = {"ppo": "tab:blue", "sac": "tab:orange"}
LEVEL_STYLES = {
    "passive": ("0.3", "--"),
    "lqr": ("tab:green", "-."),
    "lqr_preview": ("tab:red", ":"),
}


class Curve:
    """One run's evaluations: ``timesteps`` (n,) and ``cost`` (n,) on its evaluation episodes."""

    def __init__(self, run_dir: pathlib.Path) -> None:
        self.run_dir = run_dir
        config, _ = read_run(run_dir)
        self.env_id, self.algo, self.seed = config["env_id"], config["algo"], config["seed"]
        self.env_kwargs: dict[str, Any] = config["env_kwargs"]
        self.eval_seeds: list[int] = config["eval_seeds"]
        self.wrappers = measure_wrappers(run_wrappers(config))
        self.wrapper = json.dumps([(c.__name__, kw) for c, kw in self.wrappers], sort_keys=True)
        self.timesteps, self.cost = read_evaluations(run_dir / "eval" / "evaluations.npz")

    @property
    def group(self) -> tuple[str, str, str]:
        """Runs drawn together: same env id, env options and episode/cost wrappers (the measure)."""
        return self.env_id, json.dumps(self.env_kwargs, sort_keys=True), self.wrapper


def collect(run_dirs: list[pathlib.Path]) -> dict[tuple[str, str, str], list[Curve]]:
    """Runs with at least one evaluation, grouped by :attr:`Curve.group`."""
    groups: dict[tuple[str, str, str], list[Curve]] = defaultdict(list)
    for run_dir in run_dirs:
        if (run_dir / "eval" / "evaluations.npz").is_file():
            curve = Curve(run_dir)
            groups[curve.group].append(curve)
    return dict(groups)


def spread(curves: list[Curve]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Common timesteps and the mean, min and max cost over the runs (interpolated)."""
    end = min(c.timesteps[-1] for c in curves)
    grid = np.unique(np.concatenate([c.timesteps[c.timesteps <= end] for c in curves]))
    costs = np.array([np.interp(grid, c.timesteps, c.cost) for c in curves])
    return grid, costs.mean(axis=0), costs.min(axis=0), costs.max(axis=0)


def levels(curves: list[Curve]) -> dict[str, float]:
    """Passive and LQR costs on the group's evaluation episodes."""
    seeds = curves[0].eval_seeds
    if any(c.eval_seeds != seeds for c in curves):
        raise ValueError(f"runs of {curves[0].group} were evaluated on different episodes")
    return baseline_levels(curves[0].env_id, curves[0].env_kwargs, seeds, curves[0].wrappers)


def title(key: tuple[str, str, str]) -> str:
    """Panel title: the env and its observation options (the training distribution is in the
    run's ``config.yml``)."""
    options = json.loads(key[1])
    shown = [f"{k}={options[k]}" for k in ("preview", "observation") if k in options]
    return " ".join([key[0].split("/")[-1], *shown])


def draw(groups: dict, group_levels: dict, out: pathlib.Path) -> None:
    """One panel per group: PPO and SAC mean and spread over seeds, and the levels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(groups), figsize=(6 * len(groups), 4.2), squeeze=False)
    for ax, (key, curves) in zip(axes[0], groups.items(), strict=True):
        by_algo = defaultdict(list)
        for c in curves:
            by_algo[c.algo].append(c)
        for algo, runs in sorted(by_algo.items()):
            t, mean, lo, hi = spread(runs)
            color = COLORS.get(algo)
            ax.plot(t, mean, color=color, label=f"{algo.upper()} (mean of {len(runs)} seeds)")
            ax.fill_between(t, lo, hi, color=color, alpha=0.25, linewidth=0)
        for name, cost in group_levels[key].items():
            color, style = LEVEL_STYLES[name]
            ax.axhline(cost, color=color, linestyle=style, label=f"{name} {cost:.3f}")
        top = 1.5 * group_levels[key]["passive"]
        ax.set_ylim(0.9 * min([*group_levels[key].values(), *(c.cost.min() for c in curves)]), top)
        ax.set_title(title(key), fontsize=10)
        ax.set_xscale("log")  # SAC's budgets are a tenth of PPO's
        ax.set_xlabel("timesteps")
        relative = "PassiveRelativeReward" in key[2]
        ax.set_ylabel("cost / passive, per episode" if relative else "cost, mean -reward per step")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def table(groups: dict, group_levels: dict) -> str:
    """Markdown: final and best cost per algorithm (mean ± std over seeds), ratios to the levels."""
    lines = [
        "| env | options | controller | seeds | timesteps | final cost | best cost | "
        "/ LQR | / passive |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for key, curves in groups.items():
        lv = group_levels[key]
        for name, cost in lv.items():
            lines.append(
                f"| {key[0]} | {key[1]} | {name} | - | - | {cost:.4f} | - | "
                f"{cost / lv.get('lqr', np.nan):.3f} | {cost / lv['passive']:.3f} |"
            )
        for algo in sorted({c.algo for c in curves}):
            runs = [c for c in curves if c.algo == algo]
            final = np.array([c.cost[-1] for c in runs])
            best = np.array([c.cost.min() for c in runs])
            steps = "/".join(str(int(c.timesteps[-1])) for c in runs)
            lines.append(
                f"| {key[0]} | {key[1]} | {algo} | {len(runs)} | {steps} | "
                f"{final.mean():.4f} ± {final.std():.4f} | {best.mean():.4f} | "
                f"{final.mean() / lv.get('lqr', np.nan):.3f} | "
                f"{final.mean() / lv['passive']:.3f} |"
            )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> str:
    """Entry point of ``python -m train.curves``; returns the table's text."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dirs", nargs="*", type=pathlib.Path, help="run folders (default: all)")
    parser.add_argument("--runs", type=pathlib.Path, default=pathlib.Path("runs"))
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/training"))
    args = parser.parse_args(argv)
    run_dirs = args.run_dirs or sorted(p.parent for p in args.runs.glob("*/config.yml"))
    try:
        groups = collect(run_dirs)
        if not groups:
            raise ValueError(f"no run with evaluations in {args.run_dirs or args.runs}")
        group_levels = {key: levels(curves) for key, curves in groups.items()}
    except (OSError, ValueError) as exc:
        fail(exc)
    draw(groups, group_levels, args.out / "curves.png")
    text = (
        "Cost = mean -reward per step on the fixed evaluation episodes of train.envs; with "
        "PassiveRelativeReward, each episode's cost ratio to passive (final: last evaluation; "
        "± over seeds).\n\n" + table(groups, group_levels)
    )
    (args.out / "curves.md").write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
