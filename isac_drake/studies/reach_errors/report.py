"""The reach-error section of the study's report (markdown)."""

from __future__ import annotations

from isac_drake.studies.config import (
    ALIGNED_TARGET, CI_LOWER_TARGET, MAX_INSIDE_CORRECTIONS, MAX_TIME_RATIO)
from isac_drake.studies.wording import plural


def _span(w) -> str:
    lo, hi = w
    return ("none" if lo is None and hi is None else
            f"{'-inf' if lo is None else f'{lo:+.1f}'} to {'+inf' if hi is None else f'{hi:+.1f}'}"
            " deg")


def _estimator_lines(est: dict) -> list[str]:
    """The misalignment estimate per axis (out of fold on the teaching trials)."""
    axes = est.get("axes")
    if not axes:
        return ["", f"No misalignment estimate: {est.get('problem', 'unknown')}."]
    lines = ["", f"The misalignment estimate, out of fold on its {est['n_trials']} teaching "
             f"trials (windows: those and {est['outcome_trials']} sweep outcomes):", "",
             "| axis | taught span | RMS uncorrected | RMS error | R^2 | median / 95th pct. "
             "error | 90 % covers | median half-width | window | aligned interval fits | "
             "corrected |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for axis, a in axes.items():
        fits = a["aligned_interval_fits"]
        lines.append(
            f"| {axis} | {a['range_deg'][0]:+.1f} to {a['range_deg'][1]:+.1f} deg | "
            f"{a['uncorrected_rms_deg']:.1f} deg | {a['rms_deg']:.1f} deg | {a['r2']:.2f} | "
            f"{a['median_abs_deg']:.1f} / {a['p95_abs_deg']:.1f} deg | "
            f"{100 * a['coverage90']:.0f} % | {a['median_half_width_deg']:.1f} deg | "
            f"{_span(a['window_deg'] or (None, None)) if a['window_deg'] else 'none'} | "
            f"{'-' if fits is None else f'{100 * fits:.0f} %'} | "
            f"{'yes' if a['corrected'] else 'no'} |")
    return lines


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


def _placement_lines(drawn: dict) -> list[str]:
    """Where the servo put the palm at the end of each trial's first reach."""
    out = []
    for name, label in (("reflex", "with the reflex"), ("no_reflex", "without it")):
        p = (drawn.get(name) or {}).get("placement")
        if p and p.get("error_3d"):
            e3, eh = p["error_3d"], p["error_horizontal"]
            out.append(f"- Palm at the end of the first reach, {label} "
                       f"({'/'.join(p['modes'])} servo, {p['n']} reaches): "
                       f"{e3['median_mm']:.2f} mm median, {e3['p95_mm']:.2f} mm 95th "
                       f"percentile from its taught place at the true pole (target 1.0 / "
                       f"3.0 mm), {eh['median_mm']:.2f} / {eh['p95_mm']:.2f} mm horizontally; "
                       f"servo lost: {p['servo_lost']}.")
    if out:
        out.append("  (The same against a perfect camera and the open-loop reach, side by side: "
                   "`scripts/bench_servo.py`, BENCHMARKS.md.)")
    return out


def reach_error_markdown(reach: dict) -> list[str]:
    reflex = reach["drawn"].get("reflex")
    lines = _headline_lines(reach)
    lines += _estimator_lines(reach.get("estimator") or {})
    lines += _placement_lines(reach["drawn"])
    lines += _inside_window_lines(reach.get("inside_window") or {})
    if reflex:
        lines += _reflex_lines(reflex, reach["drawn"].get("no_reflex"))
    return lines + _sweep_lines(reach) + [""]


def _headline_lines(reach: dict) -> list[str]:
    """The drawn errors, the supervisor's rule, and the held rate against its target."""
    lo, hi = reach["roll_range_deg"]
    reflex, baseline = reach["drawn"].get("reflex"), reach["drawn"].get("no_reflex")
    # the targets' own rule (studies.config.targets): the rate and its interval
    rate_met = bool(reflex and reflex["success_rate"] is not None
                    and reflex["success_rate"] >= ALIGNED_TARGET)
    ci_lo = reflex["success_ci95"][0] if reflex and reflex.get("success_ci95") else None
    ci_met = ci_lo is not None and ci_lo >= CI_LOWER_TARGET
    return [
        "", "## Reach errors as they come", "",
        f"The open world's model (taught on the grid), each pole drawn from the region and "
        f"found by the head camera, each reach's error drawn from the autonomy scenario's "
        f"distribution: roll uniform in [{lo:g}, {hi:g}] deg, pitch and yaw gaussian with "
        f"{reach['pitch_yaw_scale']:g} x the operator's spread, the position error the "
        f"camera's own. The supervisor decides by `method: {reach.get('method', 'estimate')}`: "
        "the misalignment estimate of each axis with its 90 % interval, fused over the "
        "trial's approaches, against the acceptance windows learned from the teaching "
        "trials' and the sweeps' outcomes (aligned: grasp; misaligned: correct by the fused "
        "estimate and re-check; uncertain: correct only if the reach is expected to hold less "
        f"often as it is than after a correction), at most {reach['max_retries']} "
        "re-approaches.", "",
        f"- **With the reflex: {_rate(reflex)}** (target >= {100 * ALIGNED_TARGET:.0f} % "
        f"with its interval reaching {100 * CI_LOWER_TARGET:.0f} %: "
        f"{'**met**' if rate_met and ci_met else '**not met**'}"
        + ("" if rate_met and ci_met or ci_lo is None else
           f"; the rate {'meets' if rate_met else 'misses'} {100 * ALIGNED_TARGET:.0f} %, the "
           f"interval {'reaches' if ci_met else 'stops at'} {100 * ci_lo:.0f} %")
        + f"); without it: {_rate(baseline)}.",
    ]


def _inside_window_lines(inside: dict) -> list[str]:
    """Reaches already inside the roll window: corrections and time they cost."""
    if not inside:
        return []
    w = inside["window_deg"]
    r, n = inside.get("reflex") or {}, inside.get("no_reflex") or {}
    ratio = inside.get("time_ratio")
    return [
        "", f"Reaches whose first roll was inside the learned roll window "
        f"({_span(w)}): {r.get('trials', 0)}; corrected {_num(r.get('mean_corrections'))} "
        f"times each on average (target <= {MAX_INSIDE_CORRECTIONS:g}). Time to a held grasp "
        f"over every held trial with the reflex: {_num(ratio, '.2f')} x that of those "
        f"aligned reaches without it ({_num(n.get('mean_time_to_hold_s'), '.1f', ' s')}; "
        f"target <= {MAX_TIME_RATIO:g} x)."]


def _reflex_lines(reflex: dict, baseline: dict | None) -> list[str]:
    """The roll estimate against the truth, the corrections, and the roll bins."""
    cal = reflex.get("estimate_calibration") or {}
    lines = ["", "The roll estimate against the truth the trial files record "
             "(re-approaches: the first error plus the corrections made), and how often "
             "its 90 % interval covered it (target 85-95 %):", "",
             "| approaches | n | median abs. error | 95th percentile | interval covers |",
             "|---|---|---|---|---|"]
    for key, label in (("first", "first reach"),
                       # (the pipes escaped: inside a table cell)
                       ("first_taught", "first reach, \\|roll\\| <= "
                                        f"{cal.get('taught_deg', 0):g} deg (taught)"),
                       ("reapproach", "re-approaches"),
                       ("reapproach_fused", "re-approaches, fused estimate")):
        c = (cal.get(key) or {})
        if c:
            x = c["roll"]
            lines.append(f"| {label} | {c['n']} | {x['median_abs']:.1f} deg | "
                         f"{x['p95_abs']:.1f} deg | {100 * x['coverage90']:.0f} % |")
    lines += ["", "![the roll estimate against the truth](estimate_calibration.png)", "",
              f"- Corrections per trial (mean): {_num(reflex['mean_corrections'])}; time to "
              f"a held grasp (mean over the successes): "
              f"{_num(reflex['mean_time_to_hold_s'], '.1f', ' s')} (without the reflex: "
              f"{_num(baseline and baseline['mean_time_to_hold_s'], '.1f', ' s')}).",
              "- The supervisor's last verdict before the grasp: "
              + ", ".join(f"{k} {v}" for k, v in reflex["status"].items() if v) + ".",
              "", "Per bin of the actual roll of the first reach (5 deg bins):", "",
              "| roll bin | trials | held, with the reflex | corrections | time to hold "
              "| held, without | time to hold, without |", "|---|---|---|---|---|---|---|"]
    for key, e in sorted(reflex["by_roll_bin"].items(), key=lambda kv: float(kv[0])):
        b = (baseline or {}).get("by_roll_bin", {}).get(key) or {}
        lines.append(f"| {float(key):+g} deg | {e['trials']} | {_rate(e)} | "
                     f"{e['mean_corrections']:.2f} | "
                     f"{_num(e.get('mean_time_to_hold_s'), '.1f', ' s')} | {_rate(b)} | "
                     f"{_num(b.get('mean_time_to_hold_s'), '.1f', ' s')} |")
    return lines


def _sweep_lines(reach: dict) -> list[str]:
    """Success and slip at fixed errors of one axis, and the windows they give."""
    sweeps = reach["sweeps"]
    lines = ["", "### How misalignment decides the grasp", "",
             "Success (the contact physics' pull test) and slip at fixed errors of one axis, "
             "the others at their spread (roll 0 with its "
             f"{reach['execution_error_std_deg']:g} deg execution error when pitch or yaw is "
             "swept).", "", "![success against the reach error](success_vs_roll.png)",
             ""]
    per_value = sorted({e["trials"] for axis, runs in sweeps.items() for run in runs.values()
                        for e in run[f"by_{axis}"].values()})
    if per_value:
        n = (plural(per_value[0], "trial") if len(per_value) == 1
             else f"{per_value[0]}-{per_value[-1]} trials")
        lines += [f"{n} per value. The windows the supervisor decides by are those of "
                  "the estimate's table above, learned from every teaching and sweep outcome at "
                  "once; the per-value windows below are the sweeps' alone"
                  + (" and, at this few trials per value, coarse (a value counts only if all "
                     "its trials held; `isac-smc experiment --sweeps` runs 10 per value)"
                     if per_value[0] < 10 else "") + ".", ""]
    for axis, w in reach.get("windows", {}).items():
        span = ("none: fewer than that held even at 0" if w["lo_deg"] is None
                else f"{w['lo_deg']:+g} to {w['hi_deg']:+g} deg")
        lines.append(f"- Acceptance window in {axis} (>= {100 * w['success_at_least']:.0f} % "
                     f"held without the reflex at each value): {span}.")
    for axis, runs in sweeps.items():
        names = list(runs)
        lines += ["", f"| {axis} | " + " | ".join(
            f"held, {'with' if n == 'reflex' else 'without'} the reflex | slip [mm]"
            for n in names) + " |", "|---|" + "---|---|" * len(names)]
        for v in sorted(runs[names[0]][f"by_{axis}"], key=float):
            cells = []
            for n in names:
                e = runs[n][f"by_{axis}"].get(v)
                cells += [_rate(e), _num(e and e["mean_slip_mm"], ".1f")]
            lines.append(f"| {float(v):+g} deg | " + " | ".join(cells) + " |")
    return lines
