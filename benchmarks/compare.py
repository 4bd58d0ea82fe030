"""The controller comparison: passive, optimised passive, skyhook family, LQR, preview LQR, RL.

``python -m benchmarks.compare`` runs suite v1 (every track of ``macpherson_gym.tracks``, or
``--track NAME``; :mod:`benchmarks.compare_v1`, ``results/compare-v1/``).
``python -m benchmarks.compare --suite v0`` evaluates every controller on the versioned
evaluation suite (:mod:`macpherson_gym.evaluation`) for both envs, prints the summary table
and writes ``results/compare/`` (``summary.md``, ``scenarios.csv``, ``pareto.png``,
``bump.png``). Ratios are to default passive on the same road seeds; the normalised score is 0
for passive and 1 for LQR; intervals are 95 % over road seeds. RL policies are evaluated when
shipped in ``agents/policies/`` and skipped with a message otherwise. ``--quick`` is a small
version for CI.

Only the full default run writes ``results/compare/`` (the committed results). A partial run,
any option that changes what is computed (``--quick``, ``--envs``, ``--seeds``,
``--no-optimise``, ``--opt-episodes``, ``--opt-evals``, ``--frontier-seeds``), writes
``runs/compare-quick/`` (``--quick``) or ``runs/compare-partial/`` (git-ignored) unless
``--out`` says otherwise, and refuses an ``--out`` inside ``results/``. The work is spread over
``--workers`` processes (default: all cores); the files do not depend on the number.
"""

from __future__ import annotations

import argparse
import functools
import os
import pathlib
import sys
from typing import Any

import gymnasium as gym

from benchmarks.compare_jobs import (
    Controller,
    Job,
    evaluate_controller,
    frontier_records,
    lqr_weighted,
    optimise,
    run_jobs,
    scaled_handling,
    short_name,
)
from benchmarks.compare_report import write_report
from benchmarks.progress import Progress
from macpherson_gym import agents
from macpherson_gym.evaluation import SUITE
from macpherson_gym.scoring import ratio_to

SUITES = ("v0", "v1")  # --suite: v1 (the default, benchmarks.compare_v1) or v0 (this module)
ENV_IDS = ("macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0")
PREVIEW_STEPS = 50  # 0.5 s of road preview at dt = 0.01 s
OUT = pathlib.Path("results/compare")  # the full default run only
QUICK_OUT = pathlib.Path("runs/compare-quick")  # --quick (runs/ is git-ignored)
PARTIAL_OUT = pathlib.Path("runs/compare-partial")  # any other partial run
RESULTS = "results"  # where partial runs may not write (relative to the cwd and to the repo)
REPO = pathlib.Path(__file__).resolve().parents[1]
#: The comfort-oriented preview task: the reward's handling weight times this factor (McPherson
#: 34.8 -> 8.7). Preview LQR designed for it cuts Wk by ~45 % at less tyre load than passive,
#: the yardstick of a preview policy trained with the same weights (README, Training).
COMFORT_HANDLING_FACTOR = 0.25
QUICK = ("ISO-B@20", "ISO-C@20", "bump-5cm@10", "step-5cm@10")
FRONTIER_FACTORS = (0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0)
#: the options that change what is computed, with the full run's values
FULL_RUN = {
    "envs": list(ENV_IDS),
    "seeds": 5,
    "quick": False,
    "no_optimise": False,
    "opt_episodes": 8,
    "opt_evals": 40,
    "frontier_seeds": 2,
}
#: what --quick sets, unless given explicitly
QUICK_RUN = {"seeds": 2, "opt_episodes": 2, "opt_evals": 8, "frontier_seeds": 1}


def comfort_weights(env: gym.Env) -> dict[str, float]:
    """Reward weights of the comfort-oriented preview task for ``env``."""
    return scaled_handling(env, COMFORT_HANDLING_FACTOR)


def make_agent(name: str, env: gym.Env, comfort: bool = False) -> Any:
    """``agents.make(name, env)``, designed for the comfort weights if ``comfort``."""
    return (
        agents.make(name, env, weights=comfort_weights(env)) if comfort else agents.make(name, env)
    )


def shipped_policy(path: pathlib.Path, env: gym.Env) -> Any:
    """The policy stored at ``path`` (the same for every env)."""
    return agents.policy.load_policy(path)


def controllers(env_id: str, log) -> list[Controller]:
    """The controllers compared on ``env_id`` (RL ones only where a policy is shipped), without
    the optimised passive car (its parameters come from a search)."""
    out = [
        Controller(n, functools.partial(make_agent, n))
        for n in ("passive", "skyhook", "groundhook", "hybrid", "lqr")
    ]
    out.append(
        Controller(
            "lqr_preview", functools.partial(make_agent, "lqr_preview"), {"preview": PREVIEW_STEPS}
        )
    )
    out.append(
        Controller(
            "lqr_preview_comfort",  # designed for comfort, scored on the reward
            functools.partial(make_agent, "lqr_preview", comfort=True),
            {"preview": PREVIEW_STEPS},
        )
    )
    for algo in ("ppo", "sac"):
        base = agents.shipped_policy_path(env_id, algo)
        paths = sorted(base.parent.glob(f"{base.stem}*.npz"))  # e.g. also ..._ppo_preview50.npz
        if not paths:
            log(f"{env_id}: no shipped {algo} policy ({base}): skipped")
        for path in paths:
            options = dict(agents.policy.load_policy(path).env_options)
            name = algo + path.stem[len(base.stem) :]
            out.append(Controller(name, functools.partial(shipped_policy, path), options))
    return out


def frontier_point(factor: float, records: list, passive: list) -> dict[str, float]:
    """ISO mean ratios to passive of the LQR designed with the handling weight times ``factor``."""
    point = {"factor": factor}
    for key in ("acc_wk_rms", "tyre_load_ratio_rms", "travel_rms_m"):
        ratios = ratio_to(records, passive, key)
        point[key] = float(sum(sum(v) / len(v) for v in ratios.values()) / len(ratios))
    return point


def _episodes(scenarios, n_seeds: int) -> int:
    return sum(n_seeds if s.random else 1 for s in scenarios)


def run(args: argparse.Namespace) -> dict[str, dict[str, list]]:
    """Evaluate every controller on every env; ``{env_id: {controller: records}}``.

    Also sets ``args.frontier`` (``{env_id: points}``) and ``args.histories`` (``{env_id:
    {controller: bump rollout}}``) for the report.
    """
    scenarios = SUITE if not args.quick else tuple(s for s in SUITE if s.name in QUICK)
    iso = tuple(s for s in scenarios if s.random)
    f_seeds = min(args.frontier_seeds, args.seeds)
    notes: dict[str, list[str]] = {env_id: [] for env_id in args.envs}
    ctrls = {env_id: controllers(env_id, notes[env_id].append) for env_id in args.envs}
    n_eval = _episodes(scenarios, args.seeds) + 1  # + the bump history

    def evaluation(env_id: str, c: Controller) -> Job:
        return Job(
            ("eval", env_id, c.name),
            c.name,
            evaluate_controller,
            (env_id, c, scenarios, args.seeds, True),
            n_eval,
        )

    jobs = []
    if not args.no_optimise:
        jobs += [
            Job(
                ("opt", env_id),
                f"{short_name(env_id)} optimised passive",
                optimise,
                (env_id, args.opt_episodes, args.opt_evals),
                args.opt_episodes * args.opt_evals,
            )
            for env_id in args.envs
        ]
    jobs += [evaluation(env_id, c) for env_id in reversed(args.envs) for c in ctrls[env_id]]
    if args.frontier_seeds and iso:
        jobs += [
            Job(
                ("frontier", env_id, f),
                f"LQR frontier x{f:g}",
                frontier_records,
                (env_id, functools.partial(lqr_weighted, handling_factor=f), iso, f_seeds),
                _episodes(iso, f_seeds),
            )
            for env_id in args.envs
            for f in FRONTIER_FACTORS
        ]

    records: dict[tuple, Any] = {}

    def on_done(job: Job, result: Any) -> list[Job]:
        kind, env_id = job.key[:2]
        if kind != "opt":
            records[job.key] = result
            return []
        opt = result
        notes[env_id].insert(
            0,
            f"{env_id}: optimised passive ks x{opt.ks_factor:.3f}, "
            f"cs x{opt.cs_factor:.3f} (cost {opt.nominal_cost:.4f} -> "
            f"{opt.cost:.4f} on {args.opt_episodes} default episodes, "
            f"{opt.evaluations} evaluations)",
        )
        passive_opt = Controller(
            "passive_opt", functools.partial(make_agent, "passive"), {"params": opt.params}
        )
        ctrls[env_id].insert(1, passive_opt)
        return [evaluation(env_id, passive_opt)]

    total = sum(j.episodes for j in jobs) + (0 if args.no_optimise else n_eval * len(args.envs))
    with Progress(total, "compare") as bar:
        run_jobs(jobs, args.workers, bar, on_done)

    results: dict[str, dict[str, list]] = {}
    args.frontier, args.histories = {}, {}
    for env_id in args.envs:
        results[env_id] = {c.name: records[("eval", env_id, c.name)][0] for c in ctrls[env_id]}
        args.histories[env_id] = {
            c.name: records[("eval", env_id, c.name)][1] for c in ctrls[env_id]
        }
        if args.frontier_seeds and iso:
            passive = results[env_id]["passive"]
            args.frontier[env_id] = [
                frontier_point(f, records[("frontier", env_id, f)], passive)
                for f in FRONTIER_FACTORS
            ]
    for env_id in args.envs:
        for line in notes[env_id]:
            print(line)
    return results


def partial_options(
    args: argparse.Namespace, full_run: dict[str, Any] | None = None
) -> list[str]:
    """The settings of a partial run that differ from the full run's (``full_run``, default the
    v0 comparison's :data:`FULL_RUN`) as options (``["--quick", "--seeds 2", ...]``); empty for
    the full run."""
    out = []
    for key, full in (FULL_RUN if full_run is None else full_run).items():
        value = getattr(args, key)
        if value != full:
            option = "--" + key.replace("_", "-")
            text = " ".join(value) if isinstance(value, list) else str(value)
            out.append(option if isinstance(value, bool) else f"{option} {text}")
    return out


def _inside_results(path: pathlib.Path) -> bool:
    path = path.resolve()
    roots = {(base / RESULTS).resolve() for base in (pathlib.Path.cwd(), REPO)}
    return any(path == root or root in path.parents for root in roots)


def _count(minimum: int):
    """An argparse type: an integer >= ``minimum``."""

    def parse(text: str) -> int:
        n = int(text)
        if n < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {n}")
        return n

    parse.__name__ = "integer"  # argparse's message: "invalid integer value"
    return parse


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line, with the defaults filled in, ``partial`` (the options of a partial
    run, empty for the full run) and ``out`` resolved; ``SystemExit`` with an ``error:`` line
    for a partial run told to write inside ``results/``."""
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.compare --suite v0",
        description=__doc__.splitlines()[0],
        epilog=f"Where runs write: the full default run (no option but --out/--workers) writes "
        f"{OUT}/, the committed results; --quick writes {QUICK_OUT}/, any other partial run "
        f"(--envs, --seeds, --no-optimise, --opt-*, --frontier-seeds) {PARTIAL_OUT}/ (runs/ "
        "is git-ignored). --out DIR overrides that, but a partial run may not write inside "
        "results/. The written files do not depend on --workers.",
    )
    parser.add_argument("--envs", nargs="+", default=list(ENV_IDS))
    parser.add_argument("--seeds", type=_count(1), help="road seeds per ISO scenario (5; quick: 2)")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="4 scenarios and, unless given, 2 seeds, a 2 x 8 search, 1 frontier seed (CI)",
    )
    parser.add_argument("--no-optimise", action="store_true", help="skip optimised passive")
    parser.add_argument(
        "--opt-episodes", type=_count(1), help="episodes per search point (8; quick: 2)"
    )
    parser.add_argument("--opt-evals", type=_count(1), help="search points at most (40; quick: 8)")
    parser.add_argument(
        "--frontier-seeds",
        type=_count(0),
        help="road seeds of the LQR frontier (2; quick: 1; 0: none)",
    )
    parser.add_argument(
        "--out",
        type=pathlib.Path,
        default=None,
        help=f"output directory (default: {OUT} for the full run, {QUICK_OUT} "
        f"for --quick, {PARTIAL_OUT} for other partial runs)",
    )
    parser.add_argument(
        "--workers",
        type=_count(1),
        default=default_workers(),
        help="worker processes (default: all cores, here %(default)s; 1: run "
        "serially in this process)",
    )
    args = parser.parse_args(argv)
    for key, value in (QUICK_RUN if args.quick else FULL_RUN).items():
        if getattr(args, key) is None:  # options given explicitly win over --quick's
            setattr(args, key, value)
    args.partial = partial_options(args)
    if args.out is None:
        args.out = OUT if not args.partial else QUICK_OUT if args.quick else PARTIAL_OUT
    elif args.partial and _inside_results(args.out):
        parser.error(
            f"--out {args.out}: a partial run ({' '.join(args.partial)}) may not "
            f"write inside results/ (only the full default run writes {OUT}); "
            f"leave --out out ({QUICK_OUT if args.quick else PARTIAL_OUT}) or "
            "choose a directory outside results/"
        )
    return args


def main(argv: list[str] | None = None) -> None:
    """``--suite v0``: the v0 comparison (this module, ``results/compare/``, as before);
    otherwise suite v1, every track or ``--track NAME`` (:mod:`benchmarks.compare_v1`)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    suite = argparse.ArgumentParser(add_help=False)
    suite.add_argument("--suite", choices=SUITES, default="v1")
    known, rest = suite.parse_known_args(argv)
    if known.suite == "v1":
        from benchmarks import compare_v1

        compare_v1.main(argv)
        return
    args = parse_args(rest)
    results = run(args)
    print(write_report(results, args))


if __name__ == "__main__":
    main()
