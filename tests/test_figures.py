"""What the figures and the reports show a reader: a 0 % bar that is seen,
counts legible on dark cells, no panel that is always zero, curves that can
be told apart, legends that cover nothing, every threshold with its unit
and every target met or not met in words; and every figure legible at its
saved size (fonts >= 9 pt, >= 100 dpi, no text on another or cut off).
Synthetic inputs only (no simulation)."""

from __future__ import annotations

from unittest import mock

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.text import Text
from PIL import Image

from isac_drake.smc.events import SensoryEvent, learn_events
from isac_drake.studies.experiment import figures as autonomy_figures
from isac_drake.studies.figure_style import DPI, MIN_FONT_PT, save, text_colour
from isac_drake.studies.paper_tables import figures
from synthetic_trials import NAMES, make_trial

CATEGORIES = (-10, 0, 10)
METHODS = ("lag0", "maxlag", "corr_less_auto", "svd", "mlp")


def drawn_texts(fig) -> list:
    """(text, window extent) of every non-empty text the figure draws."""
    seen = []
    draw = Text.draw

    def recording(self, renderer):
        draw(self, renderer)
        if self.get_visible() and self.get_text().strip():
            seen.append((self, self.get_window_extent(renderer)))

    with mock.patch.object(Text, "draw", recording):
        fig.canvas.draw()
    return seen


def assert_legible(fig, tmp_path):
    texts = drawn_texts(fig)
    assert texts
    page = fig.bbox
    for t, box in texts:
        assert t.get_fontsize() >= MIN_FONT_PT, (t.get_text(), t.get_fontsize())
        assert (box.x0 >= page.x0 - 1 and box.x1 <= page.x1 + 1 and box.y0 >= page.y0 - 1
                and box.y1 <= page.y1 + 1), f"{t.get_text()!r} is cut off"
    for i, (a, p) in enumerate(texts):
        for b, q in texts[i + 1:]:
            overlap = (min(p.x1, q.x1) - max(p.x0, q.x0), min(p.y1, q.y1) - max(p.y0, q.y0))
            assert min(overlap) <= 1, f"{a.get_text()!r} overlaps {b.get_text()!r}"
    save(fig, tmp_path / "f.png")
    assert min(Image.open(tmp_path / "f.png").info["dpi"]) >= DPI - 0.5 >= 99


def _summary(rates: dict) -> dict:
    return {"by_roll": {str(r): {"trials": 1, "success_rate": v} for r, v in rates.items()}}


def _tables(confusion, methods=METHODS) -> dict:
    cell = {"mean": 0.5, "ci95": [0.4, 0.6], "n_splits": 4, "confusion": confusion}
    return {m: {s: dict(cell) for s in ("ft6", "ft6+z", "ft6+xyz", "salient", "all")}
            for m in methods}


# ---------------------------------------------------------------- figures


def test_a_zero_bar_is_marked_and_labelled_and_a_missing_roll_is_named(tmp_path):
    runs = {"without the reflex": _summary({-10: 0.0, 0: 1.0}),
            "with the reflex": _summary({-10: 1.0, 0: 1.0, 10: 0.0})}
    fig = autonomy_figures.success_by_roll_figure(runs, (-10, 0, 10), unseen=())
    ax = fig.axes[0]
    zero_labels = [t for t in ax.texts if t.get_text() == "0 %"]
    assert len(zero_labels) == 2  # the bars of -10 (without) and +10 (with)
    bars = {label: c for c, label in zip(ax.containers, runs)}
    for run, roll_index in (("without the reflex", 0), ("with the reflex", 2)):
        bar = bars[run].patches[roll_index]
        assert bar.get_height() == 0
        centre = bar.get_x() + bar.get_width() / 2
        assert any(abs(t.get_position()[0] - centre) < 1e-9 for t in zero_labels)
        # a marker in the run's colour on the axis, as wide as the bar
        markers = [ln for ln in ax.lines if np.allclose(ln.get_ydata(), 0)
                   and np.isclose(np.mean(ln.get_xdata()), centre)]
        assert markers and to_rgba(markers[0].get_color()) == bar.get_facecolor()
        assert markers[0].get_linewidth() >= 3
    assert [t.get_text() for t in ax.texts].count("no trials") == 1  # +10 without
    # how many trials each bar rests on, in the legend
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "without the reflex (1 per roll)", "with the reflex (1 per roll)"]
    assert_legible(fig, tmp_path)


def test_a_count_on_a_dark_cell_is_white_and_on_a_light_cell_black(tmp_path):
    assert text_colour((0.03, 0.19, 0.42, 1.0)) == "white"  # the darkest Blues
    assert text_colour((0.97, 0.98, 1.0, 1.0)) == "black"
    fig = figures.confusion_figure(_tables([[4, 0, 0], [0, 3, 1], [2, 0, 2]]), CATEGORIES,
                                   signal_set="ft6+xyz")
    for ax in fig.axes:
        colours = {t.get_text(): t.get_color() for t in ax.texts}
        assert colours["4"] == "white" and colours["0"] == "black"
        assert ax.get_images()[0].norm.vmax == 4  # one scale: the test cases per true roll
    assert "Table 2" in fig.axes[0].get_title() and "Table 6" in fig.axes[-1].get_title()
    assert_legible(fig, tmp_path)
    # with the estimate's row beside the tables (the study's): its long title wrapped
    fig = figures.confusion_figure(_tables([[4, 0, 0], [0, 3, 1], [2, 0, 2]],
                                           (*METHODS, "estimate")), CATEGORIES,
                                   signal_set="ft6+xyz")
    assert "Beside the tables" in fig.axes[-1].get_title()
    assert_legible(fig, tmp_path)


def _characteristic(n_channels=19, constant=("touch_1", "touch_2")):
    rng = np.random.default_rng(0)
    chars = {c: rng.normal(size=(n_channels, 30)) for c in CATEGORIES}
    for c in chars.values():
        for name in constant:
            c[NAMES.index(name)] = 0.0
    return chars


def test_a_channel_that_never_changed_is_named_not_drawn(tmp_path):
    from synthetic_trials import CHANNELS

    units = [c.unit for c in CHANNELS]
    chars = _characteristic()
    assert figures.constant_channels(chars, NAMES) == ["touch_1", "touch_2"]
    fig = figures.characteristic_figure(chars, NAMES, units=units, salient=("force_x",),
                                        episode="stop")
    titles = [ax.get_title() for ax in fig.axes if ax.axison]
    assert len(titles) == len(NAMES) - 2 and not any("touch_1" in t for t in titles)
    assert "force_x [N], salient" in titles and "torque_y [N m]" in titles
    suptitle = fig.get_suptitle()
    assert "constant in every trial" in suptitle and "touch_1 [N], touch_2 [N]" in suptitle
    assert fig.get_supylabel() == "energy-normalized signal (no unit)"
    assert not any("/norm" in t.get_text() for t, _ in drawn_texts(fig))
    # one legend, for the categories, that covers no panel
    legends = [lg for ax in fig.axes for lg in ([ax.get_legend()] if ax.get_legend() else [])]
    assert len(legends) == 1
    assert [t.get_text() for t in legends[0].get_texts()] == ["-10 deg", "+0 deg", "+10 deg"]
    assert_legible(fig, tmp_path)


def test_categories_whose_lines_coincide_are_dashed_over_each_other(tmp_path):
    from synthetic_trials import CHANNELS

    chars = _characteristic()
    j = NAMES.index("force_x")
    chars[10] = chars[10].copy()
    chars[10][j] = chars[0][j]  # +10 lies on 0 in force_x
    fig = figures.characteristic_figure(chars, NAMES, units=[c.unit for c in CHANNELS],
                                        salient=(), episode="stop")
    ax = next(a for a in fig.axes if a.get_title().startswith("force_x"))
    styles = {ln.get_label(): ln.get_linestyle() for ln in ax.lines}
    assert styles["+0 deg"] == "-" and styles["+10 deg"] == "--" and styles["-10 deg"] == "-"
    legend = next(a.get_legend() for a in fig.axes if a.get_legend())
    assert {h.get_linestyle() for h in legend.legend_handles} == {"-"}  # solid in the legend


def _curve_styles(ax) -> set:
    return {(ln.get_marker(), ln.get_linestyle(), ln.get_markerfacecolor() == "none")
            for ln in ax.lines if ln.get_marker() not in (None, "None", "")}


def test_noise_curves_are_a_panel_per_method_and_coinciding_curves_stay_visible(tmp_path):
    same = [[0.0, 1.0], [0.5, 1.0], [1.0, 1.0]]
    noise = {m: {"characteristic": same, "observed": same} for m in METHODS}
    fig = figures.noise_figure(noise, chance=1 / 3)
    panels = [ax for ax in fig.axes if ax.axison]
    assert len(panels) == len(METHODS)
    for ax, method in zip(panels, METHODS):
        assert figures.METHOD_NAMES[method] in ax.get_title()
        assert len(_curve_styles(ax)) == 2  # the two modes: marker and dashes differ
    assert_legible(fig, tmp_path)


def test_the_curves_say_how_many_of_the_tables_splits_they_average():
    from isac_drake.studies.paper_tables.report import _curves_note

    same = [[0.0, 1.0], [1.0, 1.0]]
    noise = {m: {"characteristic": same, "observed": same} for m in METHODS}
    title = figures.noise_figure(noise, splits=10, of=50).get_suptitle()
    assert "mean over the first 10 of the tables' 50 splits" in title
    title = figures.exemplars_figure({"best": same}, splits=4, of=4).get_suptitle()
    assert title.endswith("mean over 4 splits")
    note = _curves_note({"curve_splits": 10, "n_splits": 50})
    assert "first 10 of the tables' 50 splits" in note and "Table 2" in note
    assert "the tables' 4 splits" in _curves_note({"curve_splits": 10, "n_splits": 4})


def test_exemplar_curves_differ_in_marker_and_dashes(tmp_path):
    pts = [[1, 1.0], [2, 1.0], [3, 1.0]]
    fig = figures.exemplars_figure({"best": pts, "random": pts, "worst": pts})
    assert len(_curve_styles(fig.axes[0])) == 3
    assert all(t.get_text().isdigit() for t in fig.axes[0].get_xticklabels())  # no 1.25
    assert_legible(fig, tmp_path)


def test_roll_estimate_figure_is_legible(tmp_path):
    pairs = [[r, r + 1.5] for r in (-15, -10, -5, 0, 5, 10, 15)]
    assert_legible(autonomy_figures.roll_estimates_figure(pairs, CATEGORIES), tmp_path)


def test_dataset_plot_one_category_legend_outside_and_channels_in_titles(tmp_path):
    from isac_drake.apps.plots import dataset_figure

    fig, drawn = dataset_figure([make_trial(c, r) for c in CATEGORIES for r in range(2)])
    assert drawn["legend"] == ["-10° (2 trials)", "+0° (2 trials)", "+10° (2 trials)"]
    (legend,) = [ax.get_legend() for ax in fig.axes if ax.get_legend()]  # one, beside the top
    fig.canvas.draw()
    box = legend.get_window_extent()
    assert not any(box.overlaps(ax.get_window_extent()) for ax in fig.axes)
    # nor on the title (a figure legend at the upper right sat level with it)
    title = fig._suptitle.get_window_extent()
    assert not box.overlaps(title) and box.y1 <= title.y0 + 1
    titles = " ".join(ax.get_title(loc="left") for ax in fig.axes)
    assert all(name in titles for name in NAMES)
    assert "S3 wrist F/T [N m]: torque_x (solid), torque_y (dashed), torque_z (dotted)" in titles
    # a channel alike in every category: the later categories dashed over the first
    from synthetic_trials import CONSTANT_CHANNEL
    assert drawn["coincident"] == {CONSTANT_CHANNEL: [0, 10]}  # the others differ
    assert_legible(fig, tmp_path)


def test_trial_plot_is_legible_with_legends_beside_the_panels(tmp_path):
    from isac_drake.apps.plots import trial_figure

    fig, drawn = trial_figure(make_trial(10, 0))
    fig.canvas.draw()
    for ax in fig.axes:
        assert not ax.get_legend().get_window_extent().overlaps(ax.get_window_extent())
    assert [t.get_text() for t in fig.axes[0].texts] == list(dict.fromkeys(
        s for s, _, _ in drawn["episodes"]))
    assert_legible(fig, tmp_path)


# ---------------------------------------------------------------- reports


def _stepped(trial):
    """torque_y jumps by 100 N m 0.2 s before each stop: a learnable event."""
    stop = next(e.time for e in trial.motor_events if e.state == "stop")
    signals = trial.signals.copy()
    signals[trial.times >= stop - 0.2, NAMES.index("torque_y")] += 100.0
    return trial.replace(signals=signals)


def test_a_learned_threshold_carries_the_unit_of_its_channels(tmp_path):
    events = learn_events([_stepped(make_trial(c, r)) for c in CATEGORIES for r in range(6)])
    ev = events["approach"]
    assert ev.channels == ("torque_y",) and ev.unit == "N m"
    assert f"|d torque_y| > {ev.threshold:.3g} N m (separation" in ev.describe()
    timed = events["stop"].describe()
    assert timed.startswith("stop -> grasp: timed, after") and timed.endswith(" s)")
    group = SensoryEvent("approach", "stop", ("torque_x", "torque_y", "torque_z"), 0.0287,
                         0.2, 2.0, 0.5, 0.05, 30.0, unit="N m")
    assert group.describe().startswith("approach -> stop: ||d torque|| > 0.0287 N m")


def test_the_model_file_keeps_the_events_unit(tmp_path):
    from isac_drake.smc.model import learn
    from isac_drake.smc.model_file import load_model, save_model

    trials = [_stepped(make_trial(c, r)) for c in CATEGORIES for r in range(6)]
    model = learn(trials)
    back = load_model(save_model(model, tmp_path / "m.h5"))
    assert back.events["approach"].unit == "N m" and back.events == model.events


def _study_results(p99_ms: dict, reflex_rate: float):
    from isac_drake.studies.config import quick_config, targets

    config = quick_config()
    rolls = {r: 1.0 for r in config.rolls}
    autonomous = {}
    for name, p99 in p99_ms.items():
        summary = _summary({r: (reflex_rate if name == "reflex" else v) for r, v in rolls.items()})
        summary["decisions"] = 7
        summary["cpu_ms"] = {"median": p99 / 2, "p99": p99, "max": p99 + 1}
        # the wall time on a loaded machine: far over the target, and not held to it
        summary["latency_ms"] = {"median": p99, "p99": 3 * p99, "max": 3 * p99 + 1,
                                 "over_5ms": 3}
        autonomous[name] = summary
    cats = {str(c): {"trials": 4, "success_rate": 1.0} for c in CATEGORIES}
    tables = _tables([[1]])
    tables["svd"]["ft6"]["mean"] = 0.1
    for row in tables.values():
        row["ft6+z"]["mean"] = 0.99
    results = {
        "config": {"jobs": 2}, "seconds": {"total": 100.0}, "failures": [],
        "teleop": {"total": {"trials": 12}, "categories": cats},
        "model": {"classifier_episode": "stop", "classifier_channels": ["force_x"],
                  "events": {"approach": "approach -> stop: ||d torque|| > 0.0287 N m"},
                  "approach_speed_mps": 0.02},
        "evaluation": {"tables": tables},
        "autonomous": autonomous,
        "targets": targets(autonomous, config)}
    return results, config


def test_study_report_says_which_target_is_not_met():
    from isac_drake.studies.experiment.report import study_markdown

    results, config = _study_results(
        {"no_reflex": 13.0, "reflex": 4.0, "reflex_category": 3.0}, reflex_rate=1.0)
    text = study_markdown(results, config)
    glance = text.split("## Targets at a glance")[1].split("## 1.")[0]
    held = results["targets"]["reflex_held_seen_rolls"]
    assert held[0] == held[1] > 0
    assert (f"Grasp held with the reflex over the seen rolls: 100 %, {held[0]}/{held[1]}, "
            "95 % CI ") in glance and "(target >= 95 %): **met**" in glance
    assert "worst 99th percentile 13.00 ms (without the reflex): **not met**" in glance
    latency = text.split("## 5. Supervisor latency")[1]
    assert ("Target: the 99th percentile of every run's decision CPU time under 5 ms: "
            "**not met**") in latency
    assert ("| without the reflex | 7 | 6.50 ms | 13.00 ms | 14.00 ms | **not met** "
            "| 13.00 ms | 39.00 ms | 40.00 ms |") in latency
    assert ("| reflex, the estimate's verdict | 7 | 2.00 ms | 4.00 ms | 5.00 ms | **met** "
            "| 4.00 ms | 12.00 ms | 13.00 ms |") in latency
    # the summary table names the paper's table and says where its figure is not met
    assert "| Table 5: SVD subspace | 10.0 % |" in text
    assert "**not met** on ft6, ft6+xyz |" in text
    assert "| Table 2: cross-correlation, lag 0 |" in text
    assert "> 0.0287 N m" in text

    results, config = _study_results({"no_reflex": 1.0, "reflex": 4.0, "reflex_category": 3.0},
                                     reflex_rate=0.5)
    text = study_markdown(results, config)
    assert "(target >= 95 %): **not met**" in text
    # met on the CPU time, though every run's wall time is over 5 ms
    assert ("Target: the 99th percentile of every run's decision CPU time under 5 ms: "
            "**met**") in text


def test_evaluation_tables_say_met_or_not_met_against_the_paper():
    from isac_drake.studies.paper_tables.report import below_paper, tables_markdown

    tables = _tables([[1]])
    tables["lag0"]["ft6"]["mean"] = 0.95
    text = tables_markdown(tables, ["ft6", "ft6+z", "salient"])
    assert "### Table 2: cross-correlation, lag 0" in text
    assert "| ft6 | 95.00 % | 40.0-60.0 % | 4 | 80.00 % | met |" in text
    assert "| ft6+z | 50.00 % | 40.0-60.0 % | 4 | 80.00 % | **not met** |" in text
    assert "| salient | 50.00 % | 40.0-60.0 % | 4 | - | - |" in text
    assert "Table 5: SVD subspace, ft6: 50.0 % < paper 73.3 %" in below_paper(tables)


@pytest.mark.parametrize("rgba,expected", [((0, 0, 0, 1), "white"), ((1, 1, 1, 1), "black"),
                                           ((0.5, 0.5, 0.5, 1), "black")])
def test_text_colour_contrasts(rgba, expected):
    assert text_colour(rgba) == expected


def _reach_results():
    """A reach-error study's results from synthetic trials (summaries as the
    study makes them)."""
    from isac_drake.data.trial import MotorEvent, Outcome, Trial
    from isac_drake.runs.summary import summarize_autonomous

    def trial(i, axis, value, success, drawn=False):
        return Trial(trial_id=f"t{i}", times=np.zeros(1), signals=np.zeros((1, 1)), channels=(),
                     motor_events=(MotorEvent(0.0, "fixation"), MotorEvent(5.0, "hold")),
                     category=0, outcome=Outcome(success=success, slip_m=0.001 * abs(value),
                                                 grip_force_n=9.0),
                     joint_times=np.zeros(1), joint_positions=np.zeros((1, 1)),
                     joint_names=("j",), seed=i, scenario_text="",
                     draws={f"{axis}_deg": value, "drawn": drawn,
                            "actual_roll_deg": value if axis == "roll" else 0.3})

    values = np.arange(-25.0, 25.1, 2.5)
    sweeps = {}
    for axis in ("roll", "pitch", "yaw"):
        runs = {"no_reflex": [trial(k, axis, v, abs(v) <= 5) for k, v in enumerate(values)]}
        if axis == "roll":
            runs["reflex"] = [trial(k, axis, v, abs(v) <= 20) for k, v in enumerate(values)]
        sweeps[axis] = {n: summarize_autonomous(ts, CATEGORIES, n == "reflex", axis=axis)
                        for n, ts in runs.items()}
    rng = np.random.default_rng(0)
    drawn_rolls = rng.uniform(-20, 20, 60)
    drawn = {n: summarize_autonomous([trial(k, "roll", r, abs(r) < (20 if n == "reflex" else 5),
                                            drawn=True) for k, r in enumerate(drawn_rolls)],
                                     CATEGORIES, n == "reflex")
             for n in ("reflex", "no_reflex")}
    return {"roll_range_deg": [-20.0, 20.0], "pitch_yaw_scale": 1.0, "method": "estimate",
            "max_retries": 3, "execution_error_std_deg": 1.0, "values_deg": list(values),
            "drawn": drawn, "sweeps": sweeps,
            "windows": {"roll": {"success_at_least": 0.9, "lo_deg": -5.0, "hi_deg": 5.0},
                        "pitch": {"success_at_least": 0.9, "lo_deg": None, "hi_deg": None}}}


def test_the_success_against_reach_error_figure_and_section(tmp_path):
    from isac_drake.studies.reach_errors.figures import success_vs_roll_figure
    from isac_drake.studies.reach_errors.report import reach_error_markdown

    reach = _reach_results()
    fig = success_vs_roll_figure(reach)
    assert_legible(fig, tmp_path)
    ax = fig.axes[0]
    assert {t.get_text() for t in ax.get_legend().get_texts()} == {
        "without the reflex", "with the reflex"}
    # two runs at the same values are drawn apart, so that neither hides the other
    xs = [line.get_xdata() for line in ax.get_lines() if line.get_linestyle() != "None"]
    assert len(xs) == 2 and np.allclose(np.abs(xs[0] - xs[1]), 0.8)
    # a 0 % bar is marked, and the counts sit inside the frame
    drawn = fig.axes[3]
    assert drawn.get_ylim()[1] > max(t.get_position()[1] for t in drawn.texts
                                     if t.get_text().startswith("n="))
    text = "\n".join(reach_error_markdown(reach))
    assert ("**With the reflex: 100 % (60/60; CI 94-100)** (target >= 95 % with its interval "
            "reaching 92 %: **met**); without it") in text
    # the rate met but not its interval: not met, and said why (the targets' own rule)
    few = _reach_results()
    few["drawn"]["reflex"].update(success_rate=0.95, success_ci95=[0.91, 0.97])
    assert ("(target >= 95 % with its interval reaching 92 %: **not met**; the rate meets 95 %, "
            "the interval stops at 91 %)") in "\n".join(reach_error_markdown(few))
    assert "| roll bin | trials | held, with the reflex | corrections | time to hold" in text
    assert ("Acceptance window in roll (>= 90 % held without the reflex at each value): "
            "-5 to +5 deg.") in text
    assert "Acceptance window in pitch" in text and "none: fewer than that held even at 0" in text
    # few trials per value: the per-value window is said to be coarse, and what decides instead
    assert "1 trial per value." in text and "coarse" in text and "--sweeps" in text
    assert "| +2.5 deg | 100 % (1/1; CI 21-100) | 2.5 |" in text  # the pitch table, no reflex
