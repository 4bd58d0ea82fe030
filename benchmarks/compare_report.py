"""Tables and figures of the controller comparison (``results/compare/``)."""

from __future__ import annotations

import argparse
import pathlib
from typing import Any

import numpy as np

from benchmarks.compare_plots import bump_figure, pareto_figure
from benchmarks.compare_targets import targets_table
from benchmarks.road_iri import add_road_iri
from benchmarks.tables import save_csv
from macpherson_gym.evaluation import SUITE_VERSION
from macpherson_gym.iri import iri_band
from macpherson_gym.scoring import iso_mean, suite_summary

KEYS = ("cost", "acc_wk_rms", "acc_rms", "vdv", "tyre_load_ratio_rms", "travel_rms_m",
        "travel_peak_m", "camber_rms_deg", "force_rms_n", "power_mean_abs_w")  # fmt: skip
ISO_KEYS = ("acc_wk_rms", "acc_rms", "tyre_load_ratio_rms", "travel_rms_m", "camber_rms_deg")
#: Significant digits of every number in scenarios.csv (means, ratios and their 95 % interval
#: half-widths alike): the rounding (at most 5e-7 relative) stays below 6 % of the narrowest
#: interval in the suite (groundhook's ratios to passive, ~9e-6 relative) and the file does not
#: carry the last bits of the floats.
CSV_DIGITS = 6


def _keys(records: list[dict]) -> tuple[str, ...]:
    return tuple(k for k in KEYS if k in records[0])


def summary_table(env_id: str, results: dict[str, list], rows: list[dict]) -> list[str]:
    """Markdown summary of one env: suite ratios, score, ISO means, the bump response."""
    lines = [f"### {env_id}", "",
             "| controller | suite cost / passive | score (0 passive, 1 LQR) | Wk acc / passive "
             "| acc RMS / passive | tyre load / passive | travel / passive | camber / passive "
             "| force RMS [N] | bump 5 cm: peak acc [m/s^2] | settling [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for name, recs in results.items():
        suite = next(r for r in rows if r["controller"] == name and r["scenario"] == "suite")
        iso = [iso_mean(rows, name, k) for k in ISO_KEYS]
        force = np.mean([r["force_rms_n"] for r in recs if r["scenario"].startswith("ISO")])
        bump = next((r for r in recs if r["scenario"] == "bump-5cm@10"), None)
        bump_txt = (f"{bump['acc_peak']:.2f} | {bump['acc_settling_s']:.2f}" if bump
                    else "- | -")  # fmt: skip
        lines.append(
            f"| {name} | {suite['cost_ratio']:.3f} | {suite.get('score', float('nan')):.2f} | "
            + " | ".join(f"{v:.3f}" if np.isfinite(v) else "-" for v in iso)
            + f" | {force:.0f} | {bump_txt} |"
        )
    return lines


def road_table(rows: list[dict]) -> list[str]:
    """Markdown table of the IRI of every scenario's road, with its agency band."""
    lines = ["Roads (IRI of the episodes' roads [m/km], mean ± 95 % CI over road seeds; "
             "band by 23 CFR 490.313: good < 1.50, fair 1.50-2.68, poor > 2.68 m/km):", "",
             "| scenario | road IRI [m/km] | band |", "|---|---|---|"]  # fmt: skip
    done = set()
    for r in rows:
        if "road_iri" in r and r["scenario"] not in done:
            done.add(r["scenario"])
            lines.append(f"| {r['scenario']} | {r['road_iri']:.2f} ± {r['road_iri_ci']:.2f} | "
                         f"{iri_band(r['road_iri'])} |")  # fmt: skip
    return lines


def scenario_table(rows: list[dict], scenario: str) -> list[str]:
    """Markdown table of one scenario with 95 % intervals."""
    road = next((r for r in rows if r["scenario"] == scenario and "road_iri" in r), None)
    iri_txt = f"road IRI {road['road_iri']:.2f} m/km; " if road else ""
    lines = [f"Scenario {scenario} ({iri_txt}mean ± 95 % CI over road seeds):", "",
             "| controller | cost | cost / passive | score | Wk acc [m/s^2] | tyre-load ratio "
             "| travel RMS [mm] |", "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        if r["scenario"] != scenario:
            continue
        lines.append(
            f"| {r['controller']} | {r['cost']:.4f} ± {r['cost_ci']:.4f} | "
            f"{r['cost_ratio']:.3f} ± {r['cost_ratio_ci']:.3f} | "
            f"{r.get('score', float('nan')):.2f} ± {r.get('score_ci', float('nan')):.2f} | "
            f"{r['acc_wk_rms']:.3f} ± {r['acc_wk_rms_ci']:.3f} | "
            f"{r['tyre_load_ratio_rms']:.4f} ± {r['tyre_load_ratio_rms_ci']:.4f} | "
            f"{1e3 * r['travel_rms_m']:.2f} ± {1e3 * r['travel_rms_m_ci']:.2f} |"
        )
    return lines


def write_csv(path: pathlib.Path, rows: list[dict[str, Any]]) -> None:
    """``rows`` as CSV: the union of their keys (env, controller, scenario first, then sorted);
    floats with :data:`CSV_DIGITS` significant digits, ``nan`` as such; a key a row lacks is an
    empty cell."""
    keys = sorted(
        {k for r in rows for k in r}, key=lambda k: (k not in ("env", "controller", "scenario"), k)
    )
    save_csv(path, rows, CSV_DIGITS, columns=keys, missing="", nan="nan")


def write_report(results: dict[str, dict[str, list]], args: argparse.Namespace) -> str:
    """Write summary.md, scenarios.csv and the figures; return the summary text."""
    out: pathlib.Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    partial = getattr(args, "partial", [])
    kind = ", quick" if args.quick else ", partial" if partial else ""
    text = [f"## Controller comparison ({SUITE_VERSION}, {args.seeds} road seeds per ISO "
            f"scenario{kind})", ""]  # fmt: skip
    if partial:
        text += [f"A partial run ({', '.join(partial)}), not the committed `results/compare/`.", ""]
    all_rows = []
    summaries = {}
    for env_id, res in results.items():
        rows = suite_summary(res, _keys(next(iter(res.values()))))
        add_road_iri(rows, env_id, res.get("passive", next(iter(res.values()))))
        summaries[env_id] = rows
        all_rows += [{"env": env_id, **r} for r in rows]
        text += summary_table(env_id, res, rows) + [""]
        iso = "ISO-C@20" if any(r["scenario"] == "ISO-C@20" for r in rows) else rows[0]["scenario"]
        text += scenario_table(rows, iso) + [""]
        text += road_table(rows) + [""]
        targets = targets_table(env_id, res)
        text += targets + [""] if targets else []
    write_csv(out / "scenarios.csv", all_rows)
    pareto_figure(summaries, getattr(args, "frontier", {}), out / "pareto.png")
    if getattr(args, "histories", None):
        bump_figure(args.histories, out / "bump.png")
    where = out.as_posix()
    text.append(
        f"Figures: `{where}/pareto.png`, `{where}/bump.png`; all scenarios with "
        f"intervals: `{where}/scenarios.csv` ({CSV_DIGITS} significant digits)."
    )
    (out / "summary.md").write_text("\n".join(text) + "\n")
    return "\n".join(text)
