"""The lean world's report (report.md): every arm on the same draws, their
paired margins over the default, the estimate against the truth, what the
robot's own state said before contact, and the targets."""

from __future__ import annotations

from isac_drake.studies.lean_world.arms import ARMS, BOUND_ARMS
from isac_drake.studies.lean_world.targets import lean_targets
from isac_drake.studies.lean_world.text import ci_text, inside_ratio, num, pct, window_text


def lean_world_section(r: dict, *, number: str = "", folder: str = "lean_world") -> list[str]:
    """The lean world's report as a section of a study's (its headings one
    level down, numbered `number`), its figures' links into `folder` (the
    lean world's folder beside the study's report.md)."""
    lines = lean_world_markdown(r).splitlines()
    out = []
    for line in lines:
        if line.startswith("# "):
            line = f"## {number}{' ' if number else ''}{line[2:]}"
        elif line.startswith("## "):
            line = "#" + line
        out.append(line.replace("](lean_", f"]({folder}/lean_"))
    return [""] + out


def lean_world_markdown(r: dict) -> str:
    lines = (_intro_lines(r) + _arms_lines(r) + _margins_lines(r) + _sweeps_section(r)
             + _estimate_lines(r) + _practice_lines(r) + _model_lines(r)
             + _pre_contact_lines(r) + ["", "## Targets", ""] + lean_targets(r))
    if r["failures"]:
        lines += ["", "## Trials that failed to simulate", ""] + [f"- {f}" for f in r["failures"]]
    lines += ["", "This run's stage times [s] (a resumed run keeps the trials it finds): "
              + ", ".join(f"{k} {v}" for k, v in r["seconds"].items())]
    return "\n".join(lines) + "\n"


def object_word(r: dict) -> str:
    """The kind of the world's object ("pole", "tube"), from results.json."""
    return r.get("object", "pole").split(",")[0]


def _turn_words(r: dict) -> str:
    if object_word(r) == "pole":
        return ""
    return (" It also stands turned about its own axis by a turn drawn uniform over its "
            "symmetry, [-45, 45) deg: on the jig the teacher's setting, a label's source (the "
            "yaw wrapped to the symmetry), in an autonomous trial hidden.")


def _intro_lines(r: dict) -> list[str]:
    """The world, the teaching, and how the default arm was chosen."""
    c = r["config"]
    thing = object_word(r)
    return [
        f"# The leaning {thing}: what aiming, the camera and the learned reflex each buy", "",
        f"The object: the {r.get('object', 'pole, 20 mm radius')}. "
        f"Every {thing} leans, by a roll and a pitch drawn per trial and hidden from the robot "
        f"(scenario `diagrams/{r['scenario']}`: grasp points anywhere in the pole region, "
        f"centre {r['region']['center']}, size {r['region']['size']} m, each holder where "
        f"its lean puts it; roll uniform +/-20 deg, pitch gaussian 3 deg). Taught on a jig: "
        f"{r['teleop']['trials']} teleoperated trials at the leans "
        f"{', '.join(f'{v:+d}' for v in c['rolls'])} deg ({r['teleop']['held']} held; "
        f"{r['teleop']['pole_not_found']} whose pole the camera did not find left out of the "
        f"learning), the operator aiming upright at the pole he sees; labels from S1 and the "
        f"jig's lean "
        f"(`smc/reflex/labels.py`), never the operator's draws. Grasp outcomes come from the "
        f"contact physics; a {thing} not found or a servo lost is a failed grasp."
        + _turn_words(r), "",
        f"**The default arm, chosen before the evaluation on {c['select']} draws of its own "
        f"for each of {len(r['selection'])} candidates** (the most held; ties: fewer "
        f"corrections per trial, then the order listed): **{ARMS[r['default']].label}** ("
        + "; ".join(f"{ARMS[n].label}: {s['held']['successes']}/{s['n']}, "
                    f"{s['corrections_per_trial']:.2f} corrections per trial"
                    for n, s in r["selection"].items()) + ").", "",
        *([f"A small run ({c['n_default']} draws for the default, {c['n_arm']} for the others, "
           "e.g. --quick): its intervals are wide and the targets below ask for 200 draws.", ""]
          if c["n_default"] < 200 else []),
    ]


def _arms_lines(r: dict) -> list[str]:
    """Every arm's held rate on the same draws, and the arms not run."""
    lines = [
        "## The arms, on the same draws", "", "![the arms](lean_arms.png)", "",
        "| arm | held | 95 % CI | not found | servo lost | median time to hold, held trials [s] | "
        "corrections / trial | last verdicts (the supervisor's; without the reflex nothing "
        "acts on them) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, a in r["arms"].items():
        mark = " (default)" if name == r["default"] else ""
        t = a["time_to_hold_s"]
        verdicts = ", ".join(f"{k} {v}" for k, v in sorted(a["last_verdicts"].items()))
        lines.append(f"| {ARMS[name].label}{mark} | {a['held']['successes']}/{a['n']} "
                     f"({pct(a['held']['rate'])}) | {ci_text(a['held']['ci95'])} | "
                     f"{a['pole_not_found']} | {a['servo_lost']} | "
                     f"{num(t['median'] if t else None)} | {a['corrections_per_trial']:.2f} | "
                     f"{verdicts} |")
    left_out = [ARMS[n].label for n in BOUND_ARMS if n not in r["arms"]]
    if left_out:
        lines += ["", f"Not run: {'; '.join(left_out)}. They only confirm a bound (each held "
                  "60/60 in the study of 2026-12-18); `--bound-arms` runs them."]
    return lines


def _margins_lines(r: dict) -> list[str]:
    """The paired margins: the default against each arm, ours against its peers."""
    default = ARMS[r["default"]].label
    return (["", f"Paired on the draws each shares with the default ({default}): "
             "the default's held rate minus the arm's, its 95 % paired-bootstrap interval, "
             "McNemar's exact p.", ""]
            + _margin_table(r["margins"], "only the default held")
            + ["", f"What the learned reflex buys: {ARMS['upright_reflex'].label} against each "
               "arm, on the draws they share (its held rate minus the arm's).", ""]
            + _margin_table(r.get("reflex_margins", {}), "only ours held"))


def _margin_table(margins: dict, second: str) -> list[str]:
    lines = [f"| against | draws | margin | 95 % CI | only the arm held | {second} "
             "| McNemar p |", "|---|---|---|---|---|---|---|"]
    for name, m in margins.items():
        if m.get("n"):
            lines.append(f"| {ARMS[name].label} | {m['n']} | {100 * m['difference']:+.1f} pts | "
                         f"{100 * m['ci95'][0]:+.1f} to {100 * m['ci95'][1]:+.1f} | "
                         f"{m['only_first']} | {m['only_second']} | {m['p_mcnemar']:.3g} |")
    return lines


def _estimate_cell(s) -> str:
    if not s:
        return "none"
    return (f"{s['roll']['median_abs']:.2f} / {s['roll']['p95_abs']:.2f} / "
            f"{pct(s['roll']['coverage90'])} (n {s['n']})")


def _estimate_lines(r: dict) -> list[str]:
    """The first reach's misalignment and the estimate's error, per arm."""
    lines = ["", "## The first reach's misalignment, and the estimate against the truth", "",
             "![the estimate](lean_estimate.png)", "",
             "The first reach's misalignment with the pole (the simulator's truth: |roll|, "
             "|pitch|); the estimate's |estimate - truth| in roll and how often its 90 % "
             "interval held the truth (coverage).", "",
             "| arm | roll: median / 95th pct abs [deg] | pitch | outside the model's roll "
             "window | estimate, first reaches: median / 95th pct abs error, 90 % coverage "
             "(roll) | re-approaches |", "|---|---|---|---|---|---|"]
    for name, a in r["arms"].items():
        f = a["first_misalignment_deg"]
        est = a["estimate"]
        lines.append(
            f"| {ARMS[name].label} | "
            + (f"{f['roll']['median_abs']:.1f} / {f['roll']['p95_abs']:.1f} | "
               f"{f['pitch']['median_abs']:.1f} / {f['pitch']['p95_abs']:.1f}" if f else "n/a | n/a")
            + f" | {pct(a['outside_roll_window'])} | {_estimate_cell(est['first'])} | "
              f"{_estimate_cell(est['reapproach'])} |")
    return lines


def _model_lines(r: dict) -> list[str]:
    """How far the reaches lie from the teaching, the model, the channel groups."""
    m = r["model"]
    oof = m["teaching_out_of_fold"]
    lines = ["", f"How far the autonomy's reaches lie from the teaching, by the estimate's "
             f"error on each: "
             f"out of fold on the jig's and the practice's trials, RMS roll "
             f"{oof['rms_deg'][0]:.1f} deg, pitch "
             f"{oof['rms_deg'][1]:.1f} deg (R^2 {oof['r2'][0]:.2f}, {oof['r2'][1]:.2f}), "
             "against the autonomy's first reaches (RMS roll: "
             + "; ".join(f"{ARMS[n].label} {a['estimate']['first']['roll']['rms']:.1f} deg"
                         for n, a in r["arms"].items() if a["estimate"]["first"]) + ")."]
    judged = [a for a, o in zip(("roll", "pitch", "yaw"), m["observable"]) if o]
    windows = ", ".join(f"{a} {w[0]:+.1f} to {w[1]:+.1f} deg" if w else f"{a} none"
                        for a, w in (m["windows"] or {}).items()) or "none"
    lines += ["", f"The model: categories {', '.join(f'{v:+d}' for v in m['categories'])} deg; "
              f"axes judged: {', '.join(judged) or 'none'}; acceptance windows: {windows}"
              + (f" ({m['reflex_problem']})" if m["reflex_problem"] else "")
              + f"; the motor program's pre-grasp roll, pitch, yaw relative to the perceived "
                f"(upright) pole {_angles(m['pregrasp_relative_deg'])} deg.", "",
              "## What each channel group carries (the teaching trials)", ""]
    return lines + _ablation_lines(r.get("ablation"))


def _ablation_lines(ablation: dict | None) -> list[str]:
    if ablation is None:
        return ["Not run: a quick run leaves it out (`LeanWorldConfig.ablation`)."]
    return [f"The misalignment estimate learned from one channel group at a time "
            f"({ablation['n']} jig trials, the '{ablation['episode']}' episode, the "
            f"estimate's own Gaussian process and out-of-fold residuals): R^2 roll / pitch and "
            f"the roll's RMS error.", "",
            "| channels | R^2 roll | R^2 pitch | roll RMS [deg] |", "|---|---|---|---|"] + [
        f"| {g} | {v['roll']:.2f} | {v['pitch']:.2f} | {v['roll_rms_deg']:.1f} |"
        for g, v in ablation["groups"].items()]


def _pre_contact_lines(r: dict) -> list[str]:
    """What S1, the F/T and proximity say of the misalignment before contact:
    of the hand's (its own error included) and of the aim's (the target)."""
    lines = ["", "## What the robot's own state says before contact", "",
             "Out-of-fold R^2 (ridge, 5 folds) of the misalignment from the mean and end of S1 "
             "(the hand's pose) and the wrist F/T over the servo's last third and the approach "
             "up to the first force change (`smc/reflex/pre_contact.py`). Near 0: nothing the "
             "robot knows before contact tells the misalignment, and below 0 it predicts "
             "worse than the labels' mean does; n/a: fewer than 10 trials.", "",
             "**Relative to the aim** (the target, <= 0.1): the object as it stood relative to "
             "the hand as it was sent (on the jig, aimed upright and unturned: the jig's "
             "settings; in an autonomous trial, the first reach's last command).", ""]
    lines += _r2_table(r.get("pre_contact_aim"))
    lines += ["", "**The hand's misalignment** (the labels on the jig, the simulator's truth "
                  "after the reach): it holds the hand's own error from its aim too (the "
                  "operator's pitch error, the arm's tracking), which S1 and the hand's weight "
                  "see.", ""]
    return lines + _r2_table(r["pre_contact"])


def _r2_table(groups: dict | None) -> list[str]:
    if not groups:
        return ["(not in this results.json)"]
    turned = any("yaw" in pc.get("S1", {}) for pc in groups.values())
    axes = "roll / pitch / turn" if turned else "roll / pitch"
    lines = [f"| trials | n | S1 {axes} | F/T {axes} | both {axes} | "
             f"proximity (sensing the object, not a target) {axes} |", "|---|---|---|---|---|---|"]
    for name, pc in groups.items():
        label = "teaching (the jig)" if name == "teaching" else ARMS[name].label
        lines.append(f"| {label} | {pc['n']} | " + " | ".join(
            " / ".join(num(pc[g][a]) for a in ("roll", "pitch", "yaw") if a in pc[g])
            if g in pc else "n/a" for g in ("S1", "S3", "S1+S3", "S4-S5")) + " |")
    return lines


def _practice_lines(r: dict) -> list[str]:
    """What practice (the sweeps' episodes in the estimate's training set) bought."""
    pr = r.get("practice")
    if not pr or not pr["trials"]:
        return []
    lines = ["", f"**Practice** (`smc/practice.py`): the {pr['trials']} sweep trials, the robot's "
             "own reaches at known leans (its approach speed and stop rule, which the "
             "operator's teaching does not have), joined the estimate's training set. The first "
             "reach's roll estimate of the teaching's model and of the practised one, offline "
             "on the same recorded episodes (|error| median / 95th pct / RMS [deg]):", ""]
    for name, g in pr["first_reach_estimate"].items():
        cells = [f"{g[k]['median_abs']:.2f} / {g[k]['p95_abs']:.2f} / {g[k]['rms']:.2f}"
                 if g.get(k) else "n/a" for k in ("teaching", "practice")]
        n = (g.get("practice") or {}).get("n", 0)
        lines.append(f"- {ARMS[name].label} (n {n}): taught only {cells[0]}; practised "
                     f"{cells[1]}")
    t = r["model"].get("teaching_only_out_of_fold")
    if t:
        lines += ["", f"Out of fold on its own training set, the teaching's model: RMS roll "
                  f"{t['rms_deg'][0]:.1f} deg (R^2 {t['r2'][0]:.2f})."]
    return lines


def _sweeps_section(r: dict) -> list[str]:
    """The no-reflex sweeps of the lean: held per value, the window they
    measure, the draws outside it, and what the reflex does inside it."""
    sw = r.get("sweeps")
    if not sw:
        return []
    lines = ["", "## Where the grasp holds: the lean swept, aiming upright without the reflex",
             "", "Each value a jig's setting, the other axis at its spread (pitch gaussian 3 deg "
             "when the roll is swept, roll 0 when the pitch is); held / trials per value. The "
             "window a sweep measures: the values around 0 where at least 90 % held.", "",
             "![the sweeps](lean_sweeps.png)", ""]
    for axis, s in sw.items():
        rows = sorted((float(v), e) for v, e in s["by_value"].items())
        lines += [f"- **{axis}**: window {window_text(s['window'])}; "
                  + ", ".join(f"{v:+g}: {round(e['success_rate'] * e['trials'])}/{e['trials']}"
                              for v, e in rows)]
    out = r.get("outside_physics_window") or {}
    none = r["arms"].get("upright_no_reflex")
    lines += ["", f"Of the {out.get('n', 0)} evaluation draws aiming upright, "
              f"{pct(out.get('roll'))} lie outside the sweep's roll window and "
              f"{pct(out.get('pitch'))} outside its pitch window; aiming upright without the "
              f"reflex, "
              f"{none['held']['successes']}/{none['n']} held." if none else ""]
    teach, learned = r["model"].get("teaching_windows"), r["model"]["windows"]
    lines += ["", "The model's acceptance windows (logistic, `smc/reflex/window.py`): from the "
              "jig's teaching outcomes alone " + _windows_text(teach) + "; from those and the "
              "sweeps' (what the arms ran) " + _windows_text(learned) + "."]
    inside = r.get("inside_physics_window") or {}
    ours, bare = inside.get("reflex") or {}, inside.get("no_reflex") or {}
    lines += ["", f"Reaches whose first roll lay inside the sweep's roll window: aiming upright "
              f"with our reflex {ours.get('trials', 0)} of them, "
              f"{num(ours.get('mean_corrections'))} corrections each, mean time to a held grasp "
              f"{num(ours.get('mean_time_to_hold_s'))} s; without the reflex "
              f"{bare.get('trials', 0)}, {num(bare.get('mean_time_to_hold_s'))} s "
              f"({num(inside_ratio(inside))} x). The mean time to a held grasp of every reach "
              f"with our reflex over that of those aligned reaches without it: "
              f"{num(inside.get('time_ratio'))} x."]
    return lines


def _windows_text(w) -> str:
    if not w:
        return "none"
    return ", ".join(f"{a} {v[0]:+.1f} to {v[1]:+.1f}" if v else f"{a} none (not corrected)"
                     for a, v in w.items())


def _angles(v) -> str:
    return "n/a" if v is None else "(" + ", ".join(f"{x:+.2f}" for x in v) + ")"
