"""The baselines over the shipped measured-like profile: ``python -m benchmarks.profile_compare``.

An example of driving the envs over a profile file (not part of the versioned suite: the
profile is synthetic, see :mod:`benchmarks.make_profile`): passive, skyhook, LQR and preview
LQR on both envs over ``macpherson_gym/data/measured_like_600m.csv`` at 20 m/s for 25 s
(500 m), one deterministic episode each. Writes ``results/profile/measured_like.md``.
"""

from __future__ import annotations

import functools
import pathlib

import numpy as np

import macpherson_gym
from benchmarks.compare import ENV_IDS, PREVIEW_STEPS, make_agent
from benchmarks.tables import markdown
from macpherson_gym import metrics
from macpherson_gym.evaluation import Scenario, evaluate
from macpherson_gym.roads import Profile

PATH = pathlib.Path(macpherson_gym.__file__).parent / "data" / "measured_like_600m.csv"
OUT = pathlib.Path("results/profile/measured_like.md")
SPEED_MPS, DURATION_S = 20.0, 25.0
CONTROLLERS = (("passive", {}), ("skyhook", {}), ("lqr", {}),
               ("lqr_preview", {"preview": PREVIEW_STEPS}))  # fmt: skip
COLUMNS = [("controller", "controller", ""), ("Wk acc [m/s^2]", "acc_wk_rms", ".3f"),
           ("Wk / passive", "wk_ratio", ".3f"), ("acc RMS [m/s^2]", "acc_rms", ".3f"),
           ("tyre-load ratio", "tyre_load_ratio_rms", ".4f"),
           ("tyre load / passive", "tyre_ratio", ".3f"), ("travel RMS [mm]", "travel_mm", ".2f"),
           ("travel peak [mm]", "travel_peak_mm", ".1f"), ("force RMS [N]", "force_rms_n", ".0f"),
           ("cost", "cost", ".4f")]  # fmt: skip


def main() -> None:
    road = Profile.from_file(PATH)
    dx = float(road.x[1] - road.x[0])
    segments = metrics.iri_segments(road.z, dx, 100.0)
    text = [
        f"Baselines over `{PATH.relative_to(PATH.parents[2])}` (synthetic, measured-like; "
        f"IRI {metrics.iri(road.z, dx):.2f} m/km, per 100 m: "
        + ", ".join(f"{v:.2f}" for v in segments)
        + f"), {SPEED_MPS:g} m/s for {DURATION_S:g} s; `python -m benchmarks.profile_compare`",
        "",
    ]
    scenario = Scenario("measured-like@20", road, SPEED_MPS, DURATION_S, False)
    for env_id in ENV_IDS:
        rows = []
        for name, kwargs in CONTROLLERS:
            (rec,) = evaluate(None, env_id, policy_factory=functools.partial(make_agent, name),
                              env_kwargs=kwargs, scenarios=(scenario,))  # fmt: skip
            rows.append(dict(rec, controller=name))
        for r in rows:
            r["wk_ratio"] = r["acc_wk_rms"] / rows[0]["acc_wk_rms"]
            r["tyre_ratio"] = r["tyre_load_ratio_rms"] / rows[0]["tyre_load_ratio_rms"]
            r["travel_mm"], r["travel_peak_mm"] = 1e3 * r["travel_rms_m"], 1e3 * r["travel_peak_m"]
        text += [f"### {env_id}", "", markdown(rows, COLUMNS), ""]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(text))
    print("\n".join(text))
    assert np.isfinite(segments).all()


if __name__ == "__main__":
    main()
