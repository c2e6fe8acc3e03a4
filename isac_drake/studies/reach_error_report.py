"""The reach-error section of the study's report (markdown)."""

from __future__ import annotations

from isac_drake.studies.study_config import ALIGNED_TARGET


def _rate(e: dict | None) -> str:
    """"92 % (110/120; 95 % CI 86-96)" of a summary or one of its rows."""
    if not e or e.get("success_rate") is None:
        return "-"
    lo, hi = e["success_ci95"]
    n = e["trials"]
    k = e.get("successes", round(e["success_rate"] * n))
    return f"{100 * e['success_rate']:.0f} % ({k}/{n}; CI {100 * lo:.0f}-{100 * hi:.0f})"


def _num(x, spec: str = ".2f", unit: str = "") -> str:
    return "-" if x is None else f"{format(x, spec)}{unit}"


def reach_error_markdown(reach: dict) -> list[str]:
    drawn, sweeps = reach["drawn"], reach["sweeps"]
    lo, hi = reach["roll_range_deg"]
    reflex, baseline = drawn.get("reflex"), drawn.get("no_reflex")
    met = bool(reflex and reflex["success_rate"] is not None
               and reflex["success_rate"] >= ALIGNED_TARGET)
    lines = [
        "", "## Reach errors as they come", "",
        f"The open world's model (taught on the grid), each pole drawn from the region and "
        f"found by the head camera, each reach's error drawn from the autonomy scenario's "
        f"distribution: roll uniform in [{lo:g}, {hi:g}] deg, pitch and yaw gaussian with "
        f"{reach['pitch_yaw_scale']:g} x the operator's spread, the position error the "
        f"camera's own. The reflex corrects by the model's roll estimate "
        f"(`correction: {reach['correction']}`), re-checks, and tries again up to "
        f"{reach['max_retries']} times; it grasps once a verdict is a confident aligned "
        "(a low-confidence one is corrected too), or when the retries are spent.", "",
        f"- **With the reflex: {_rate(reflex)}** (target >= {100 * ALIGNED_TARGET:.0f} %: "
        f"{'**met**' if met else '**not met**'}); without it: {_rate(baseline)}.",
    ]
    if reflex:
        err = reflex.get("first_estimate_error_deg") or {}
        lines += [
            f"- Corrections per trial (mean): {_num(reflex['mean_corrections'])}; time to a "
            f"held grasp (mean over the successes): "
            f"{_num(reflex['mean_time_to_hold_s'], '.1f', ' s')} (without the reflex: "
            f"{_num(baseline and baseline['mean_time_to_hold_s'], '.1f', ' s')}).",
            "- The supervisor's last verdict before the grasp: "
            + ", ".join(f"{k} {v}" for k, v in reflex["status"].items() if v) + ".",
            f"- First roll estimate against the actual roll: median |error| "
            f"{_num(err.get('median_abs'), '.1f', ' deg')}, RMS "
            f"{_num(err.get('rms'), '.1f', ' deg')}.",
            "", "Success per bin of the actual roll of the first reach (5 deg bins):", "",
            "| roll bin | trials | with the reflex | corrections (mean) | without the reflex |",
            "|---|---|---|---|---|"]
        for key, e in sorted(reflex["by_roll_bin"].items(), key=lambda kv: float(kv[0])):
            b = (baseline or {}).get("by_roll_bin", {}).get(key)
            lines.append(f"| {float(key):+g} deg | {e['trials']} | {_rate(e)} | "
                         f"{e['mean_corrections']:.2f} | {_rate(b)} |")
    lines += ["", "### How misalignment decides the grasp", "",
              "Success (the contact physics' pull test) and slip at fixed errors of one axis, "
              "the others at their spread (roll 0 with its "
              f"{reach['execution_error_std_deg']:g} deg execution error when pitch or yaw is "
              "swept).", "", "![success against the reach error](success_vs_roll.png)",
              ""]
    for axis, w in reach.get("windows", {}).items():
        span = ("none: fewer than that held even at 0" if w["lo_deg"] is None
                else f"{w['lo_deg']:+g} to {w['hi_deg']:+g} deg")
        lines.append(f"- Acceptance window in {axis} (>= {100 * w['success_at_least']:.0f} % "
                     f"held without the reflex): {span}.")
    for axis, runs in sweeps.items():
        names = list(runs)
        lines += ["", f"| {axis} | " + " | ".join(
            f"held, {'with' if n == 'reflex' else 'without'} the reflex | slip [mm]"
            for n in names) + " |", "|---|" + "---|---|" * len(names)]
        values = sorted(runs[names[0]][f"by_{axis}"], key=float)
        for v in values:
            cells = []
            for n in names:
                e = runs[n][f"by_{axis}"].get(v)
                cells += [_rate(e), _num(e and e["mean_slip_mm"], ".1f")]
            lines.append(f"| {float(v):+g} deg | " + " | ".join(cells) + " |")
    return lines + [""]
