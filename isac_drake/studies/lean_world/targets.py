"""The lean world's targets, held against one run (lean_targets): a line
each, met, not met (with the part that missed), or not measured (and why)."""

from __future__ import annotations

from isac_drake.studies.lean_world.arms import ARMS
from isac_drake.studies.lean_world.text import ci_text, inside_ratio, num, pct, window_text

TARGETS = {"default_held": 0.95, "default_ci_low": 0.92, "upright_reflex_held": 0.90,
           "first_median_deg": 1.5, "first_p95_deg": 4.0, "coverage": (0.85, 0.95),
           "pre_contact_r2": 0.1, "max_corrections_inside": 0.3, "max_time_ratio": 1.5}


def met(ok: bool | None, why: str = "") -> str:
    """"**met**", "**not met**" (and why), or "not measured" (ok None) and why."""
    if ok is None:
        return f"not measured ({why})" if why else "not measured"
    return ("**met**" if ok else "**not met**") + (f" ({why})" if why and not ok else "")


def _estimate_met(roll: dict) -> bool:
    lo, hi = TARGETS["coverage"]
    return (roll["median_abs"] <= TARGETS["first_median_deg"]
            and roll["p95_abs"] <= TARGETS["first_p95_deg"] and lo <= roll["coverage90"] <= hi)


def _estimate_why(roll: dict) -> str:
    """Which part of the estimate's target missed, in words."""
    lo, hi = TARGETS["coverage"]
    parts = []
    if roll["median_abs"] > TARGETS["first_median_deg"]:
        parts.append("median")
    if roll["p95_abs"] > TARGETS["first_p95_deg"]:
        parts.append("95th pct")
    if roll["coverage90"] > hi:
        parts.append("over-covers: the interval is too wide")
    elif roll["coverage90"] < lo:
        parts.append("under-covers: the interval is too narrow")
    return "; ".join(parts)


# The draws a target needs: an arm beside the default, the default itself.
MIN_ARM_DRAWS = 60
MIN_DEFAULT_DRAWS = 200


def lean_targets(r: dict) -> list[str]:
    """The lean world's targets held against one run, a line each: met,
    not met (with the part that missed), or not measured (and why)."""
    d = r["arms"][r["default"]]
    out = []
    rate, ci = d["held"]["rate"], d["held"]["ci95"]
    why = []
    if d["n"] < MIN_DEFAULT_DRAWS:
        why.append(f"n {d['n']} < {MIN_DEFAULT_DRAWS}")
    if rate is not None and rate < TARGETS["default_held"]:
        why.append(f"{pct(rate)} < 95 %")
    if ci is not None and ci[0] < TARGETS["default_ci_low"]:
        why.append(f"Wilson lower bound {100 * ci[0]:.0f} < 92 %")
    out.append(f"- The default ({ARMS[r['default']].label}) on >= 200 draws: held >= 95 %, "
               f"Wilson lower bound >= 92 %: {d['held']['successes']}/{d['n']}, {pct(rate)} "
               f"(CI {ci_text(ci)}): {met(not why, '; '.join(why))}")
    u = r["arms"]["upright_reflex"]
    small = u["n"] < MIN_ARM_DRAWS
    ok = None if small else u["held"]["rate"] >= TARGETS["upright_reflex_held"]
    too_few = f"n {u['n']} < {MIN_ARM_DRAWS}" if small else ""
    out.append(f"- Aim upright with our reflex >= 90 %: {u['held']['successes']}/{u['n']}, "
               f"{pct(u['held']['rate'])} (CI {ci_text(u['held']['ci95'])}): {met(ok, too_few)}")
    for arm_name, who in ((r["default"], "of the default"), ("upright_reflex",
                                                             "aiming upright with our reflex")):
        est = r["arms"][arm_name]["estimate"]
        for label, key in (("first reaches", "first"), ("re-approaches", "reapproach")):
            e = est.get(key)
            if not e:
                if key == "reapproach":
                    out.append(f"- The estimate, re-approaches {who}: not measured (no "
                               "re-approach)")
                continue
            roll = e["roll"]
            out.append(f"- The estimate, {label} {who} (roll, n {e['n']}): median "
                       f"{roll['median_abs']:.2f} deg (<= 1.5), 95th pct {roll['p95_abs']:.2f} "
                       f"(<= 4), 90 % coverage {pct(roll['coverage90'])} (85-95 %): "
                       f"{met(_estimate_met(roll), _estimate_why(roll))}")
        if arm_name == "upright_reflex" == r["default"]:
            break
    inside = r.get("inside_physics_window")
    if inside:
        c = (inside.get("reflex") or {}).get("mean_corrections")
        ratio = inside.get("time_ratio")
        none = "no reach of that arm fell inside it"
        c_ok = None if c is None else c <= TARGETS["max_corrections_inside"]
        t_ok = None if ratio is None else ratio <= TARGETS["max_time_ratio"]
        out.append(f"- Reaches inside the sweep's roll window "
                   f"({window_text(r['sweeps']['roll']['window'])}), aiming upright with our "
                   f"reflex: {num(c)} corrections each (<= 0.3): "
                   f"{met(c_ok, none if c is None else '')}; time to a held grasp, every "
                   f"reach with the reflex, {num(ratio)} x that of those aligned reaches "
                   f"without it (<= 1.5): {met(t_ok, none if ratio is None else '')} (the "
                   f"reaches inside the window alone: {num(inside_ratio(inside))} x)")

    groups = r.get("pre_contact_aim") or r["pre_contact"]
    what = "relative to the aim" if "pre_contact_aim" in r else "the hand's"

    def worst(sets):
        vals = [(v, name, g, axis) for name, pc in groups.items() if name in sets
                for g in ("S1", "S3", "S1+S3") for axis, v in pc[g].items() if v is not None]
        return max(vals, default=None)

    autonomous = [n for n in groups if n not in ("teaching", "oracle")]
    for label, sets in (("the autonomous arms (the oracle's aside)", autonomous),
                        ("the teaching (the jig)", ["teaching"])):
        w = worst(sets)
        text = "n/a" if w is None else (f"worst {w[0]:.2f} ({w[2]}, {w[3]}"
                                        + (f", {ARMS[w[1]].label}" if w[1] in ARMS else "") + ")")
        ok = None if w is None else w[0] <= TARGETS["pre_contact_r2"]
        why = "fewer than 10 trials per set" if w is None else (
            "" if ok else f"{w[2]} carries part of the object's pose before contact")
        out.append(f"- Pre-contact S1 and F/T, out-of-fold R^2 of the misalignment {what} "
                   f"<= 0.1, {label}: {text}: {met(ok, why)}")
    return out
