"""The training targets' table of the comparison: RL policies against LQR, optimised passive
and passive, with 95 % intervals over road seeds.

Road seed ``j`` of every ISO scenario is paired across controllers (same road), so each ratio is
formed seed by seed and its interval is Student's t over the ``j``: for the ISO roads the mean
over the 12 ISO scenarios of the per-seed ratio; for the suite the mean over all scenarios, the
deterministic events entering every seed with their one value.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from macpherson_gym.scoring import by_scenario, mean_ci

Records = Sequence[Mapping[str, Any]]
COMFORT_KEYS = ("acc_wk_rms", "tyre_load_ratio_rms", "travel_rms_m", "acc_rms")


def _by_seed(records: Records, key: str, iso_only: bool) -> dict[int, dict[str, float]]:
    """``{seed index j: {scenario: value}}``; events (one seed) are copied to every ``j``.

    The ``j``-th seed of a scenario (in seed order) is the same road for every controller.
    """
    per = {
        sc: [seeds[s] for s in sorted(seeds)]
        for sc, seeds in by_scenario(records, key).items()
        if not iso_only or sc.startswith("ISO")
    }
    n = max(len(values) for values in per.values())
    return {
        j: {sc: values[j] if len(values) > 1 else values[0] for sc, values in per.items()}
        for j in range(n)
    }


def paired_ratio(
    records: Records, reference: Records, key: str = "cost", iso_only: bool = True
) -> tuple[float, float]:
    """Mean over scenarios of ``records / reference``, seed by seed; (mean, 95 % half-width)."""
    own, ref = _by_seed(records, key, iso_only), _by_seed(reference, key, iso_only)
    per_seed = [np.mean([v / ref[j][sc] for sc, v in own[j].items()]) for j in own if own[j]]
    return mean_ci(per_seed)


def suite_ratio(records: Records, passive: Records, reference: Records) -> tuple[float, float]:
    """Suite cost ratio (mean over scenarios of the ratio to passive) over the reference's."""
    own, p, ref = (_by_seed(r, "cost", False) for r in (records, passive, reference))
    per_seed = []
    for j in own:
        mine = np.mean([v / p[j][sc] for sc, v in own[j].items()])
        theirs = np.mean([v / p[j][sc] for sc, v in ref[j].items()])
        per_seed.append(mine / theirs)
    return mean_ci(per_seed)


def _fmt(value: tuple[float, float]) -> str:
    return f"{value[0]:.3f} ± {value[1]:.3f}"


def targets_table(env_id: str, results: Mapping[str, Records]) -> list[str]:
    """Markdown: each RL policy (and preview LQR, the preview yardstick) against the targets."""
    names = [n for n in results if n.startswith(("ppo", "sac", "lqr_preview"))]
    if not names or "lqr" not in results:
        return []
    passive, lqr = results["passive"], results["lqr"]
    opt = results.get("passive_opt")
    lines = [
        f"Training targets on {env_id} (mean ± 95 % CI over road seeds, paired):",
        "",
        "| controller | ISO cost / LQR | suite cost / LQR | suite cost / optimised passive "
        "| ISO Wk acc / passive | ISO tyre load / passive | ISO travel / passive "
        "| ISO acc RMS / passive |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in names:
        recs = results[name]
        cells = [
            _fmt(paired_ratio(recs, lqr)),
            _fmt(suite_ratio(recs, passive, lqr)),
            _fmt(suite_ratio(recs, passive, opt)) if opt is not None else "-",
        ]
        cells += [_fmt(paired_ratio(recs, passive, key)) for key in COMFORT_KEYS]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines
