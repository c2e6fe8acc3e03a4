"""The open-world section of the study's report (markdown)."""

from __future__ import annotations


def _pct(r: dict) -> str:
    if r is None or r.get("rate") is None:
        return "-"
    lo, hi = r["ci95"]
    return f"{100 * r['rate']:.0f} % ({r['successes']}/{r['n']}; 95 % CI {100 * lo:.0f}-{100 * hi:.0f})"


def open_world_markdown(ow: dict, *, fixed_accuracy: float | None) -> list[str]:
    loc = ow["localization"]
    (cx, cy), (sx, sy) = ow["region"]["center"], ow["region"]["size"]
    lines = [
        "", "## Open world: the pole anywhere in the region, found by the head camera", "",
        f"Pole region: x {cx - sx / 2:.3f}..{cx + sx / 2:.3f} m, y {cy - sy / 2:.3f}.."
        f"{cy + sy / 2:.3f} m ({sx:.2f} m x {sy:.2f} m, the largest rectangle the arm grasps in "
        f"on a 5 cm grid: scripts/reach_map.py). {len(ow['teaching_positions'])} teaching "
        f"positions; {ow['teleop']['trials']} teleoperated trials "
        f"({ow['teleop']['successes']} held, {ow['teleop']['pole_not_found']} pole not found). "
        "", "![Held-out positions](open_world_map.png)", "",
        "### Localization (every open-world trial's estimate against the truth)", ""]
    if loc["error_mm"] is None:
        lines.append(f"No pole found in {loc['poses']} poses.")
    else:
        e, r = loc["error_mm"], loc["radius_mm"]
        lines += [
            f"{loc['poses']} poses ({', '.join(loc['source'])}): horizontal error median "
            f"{e['median']:.2f} mm, 95th percentile {e['p95']:.2f} mm, max {e['max']:.2f} mm "
            f"(target: median <= 3, 95th percentile <= 8); not found: {loc['not_found']}. "
            f"Estimated radius: median {r['median']:.1f} mm (5-95 %: {r['p5']:.1f}-"
            f"{r['p95']:.1f}; true 20.0)."]
    lopo = ow["leave_one_position_out"]
    lines += ["", "### Pre-grasp verdict, each teaching position left out of training", "",
              "A model learned (salient channels, K_p, characteristic signals) from the other "
              f"positions' trials classifies the left-out position's ({lopo['method']}): with "
              "the templates of the 3 nearest teaching positions blended at the trial's "
              "fixation target (what the supervisor does: smc/classifiers/local_templates.py), and with "
              "one template per category pooled over all positions.", "",
              "| position (x, y) [m] | blended | pooled |", "|---|---|---|"]
    for p in lopo["per_position"]:
        lines.append(f"| ({p['position'][0]:.3f}, {p['position'][1]:.3f}) | {_pct(p)} | "
                     f"{_pct(p['pooled'])} |")
    lines.append(f"| **all** | {_pct(lopo['all'])} | {_pct(lopo['pooled'])} |")
    if fixed_accuracy is not None:
        lines += ["", "Beside it, the fixed-position dataset's Table 2 accuracy (lag0, the "
                      f"model's signal set ft6+xyz, random splits): {100 * fixed_accuracy:.0f} %."]
    lines += ["", "### Autonomous at held-out positions", "",
              "| run | grasp held | first verdict correct | pole not found |", "|---|---|---|---|"]
    for name, run in ow["autonomous"].items():
        lines.append(f"| {name.replace('_', ' ')} | {_pct(run['success'])} | "
                     f"{_pct(run['first_verdict'])} | {run['pole_not_found']} |")
    lines += ["", "Per roll:", "", "| run | roll | grasp held | first verdict correct |",
              "|---|---|---|---|"]
    for name, run in ow["autonomous"].items():
        for roll, e in run["by_roll"].items():
            lines.append(f"| {name.replace('_', ' ')} | {int(roll):+d} | {_pct(e['success'])} | "
                         f"{_pct(e['first_verdict'])} |")
    return lines + [""]
