"""Is LQR optimal on the ride track's ISO cells? Its gain scaled up and down, paired by seed.

``python -m benchmarks.compare_findings`` evaluates LQR with its gain times each factor of
:data:`FACTORS` on every ISO cell of the ``ride`` track (all seeds), for both v1 models, and
prints the mean over cells of the seed-paired cost ratio to unscaled LQR with a 95 % interval
over seed replicates. An optimal gain has every ratio >= 1, and the ratios' curvature says how
flat the optimum is (the v0 audit: within ~0.3 % of the best linear law on McPherson-v0).
Writes ``results/compare-v1/ride/lqr_gain_scan.md``.
"""

from __future__ import annotations

import argparse
import functools
import pathlib

import gymnasium as gym
import numpy as np

from benchmarks.compare import default_workers
from benchmarks.compare_jobs import Controller, Job, evaluate_on_track, run_jobs
from benchmarks.progress import Progress
from macpherson_gym import agents
from macpherson_gym.scoring import mean_ci, ratio_to
from macpherson_gym.tracks import TRACKS
from macpherson_gym.versions import track_id

FACTORS = (0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.25)
MODELS = ("QuarterCar", "McPherson")
OUT = pathlib.Path("results/compare-v1/ride/lqr_gain_scan.md")


def scaled_lqr(env: gym.Env, factor: float) -> agents.Agent:
    """LQR with its state gain times ``factor``."""
    agent = agents.make("lqr", env)
    agent.k_state = factor * agent.k_state  # type: ignore[attr-defined]
    return agent


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=default_workers())
    args = parser.parse_args(argv)
    iso = tuple(sc.name for sc in TRACKS["ride"].of_kind("iso"))
    n_seeds = len(TRACKS["ride"].scenarios[0].seeds)
    jobs = [
        Job((m, f), f"{m} lqr x{f:g}", evaluate_on_track,
            (track_id(m, "ride"), Controller(f"lqr x{f:g}",
             functools.partial(scaled_lqr, factor=f)), "ride", iso, None),
            len(iso) * n_seeds)
        for m in MODELS for f in FACTORS
    ]  # fmt: skip
    records: dict[tuple, list] = {}
    with Progress(sum(j.episodes for j in jobs), "lqr gain scan") as bar:
        run_jobs(jobs, args.workers, bar, lambda job, res: records.update({job.key: res}) or [])
    lines = ["LQR's gain scaled, ride track ISO cells (12 cells x 5 seeds): mean over cells of "
             "the seed-paired cost ratio to LQR (± 95 % CI over seed replicates).", "",
             "| model | " + " | ".join(f"x{f:g}" for f in FACTORS) + " |",
             "|---|" + "---|" * len(FACTORS)]  # fmt: skip
    for m in MODELS:
        cells = []
        for f in FACTORS:
            ratios = ratio_to(records[(m, f)], records[(m, 1.0)], "cost")
            table = np.array([ratios[c] for c in iso])  # (cells, seeds)
            mean, ci = float(table.mean()), mean_ci(list(table.mean(axis=0)))[1]
            cells.append(f"{mean:.4f} ± {ci:.4f}")
        lines.append(f"| {m}-v1 | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
