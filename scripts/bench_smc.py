"""SMC speed: learning on 90 trials, classifying one episode with each
method, and the full default evaluation report.

    python scripts/bench_smc.py DATA [--write BENCHMARKS.md]

DATA: a dataset folder of teleoperated trials (e.g. isac-smc teleop
--trials-per-category 30 --out DATA).
"""

from __future__ import annotations

import argparse
import datetime
import statistics
import sys
import tempfile
import time
from pathlib import Path

from isac_drake.data.dataset import load_dataset
from isac_drake.smc.model import learn
from isac_drake.smc.signals.episodes import episodes
from isac_drake.studies.paper_tables.report import evaluate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_sim import emit, machine  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data", type=Path)
    parser.add_argument("--write", type=Path)
    args = parser.parse_args(argv)
    trials = list(load_dataset(args.data))
    learn(trials)  # warm up
    learn_s = statistics.median(_time(lambda: learn(trials)) for _ in range(3))
    model = learn(trials)
    samples = next(e.signals for e in episodes(trials[0])
                   if e.state == model.classifier_episode)
    classify_ms = {}
    for method in model.classifiers:
        model.classify(samples, method)
        n = 200
        t0 = time.perf_counter()
        for _ in range(n):
            model.classify(samples, method)
        classify_ms[method] = (time.perf_counter() - t0) / n * 1e3
    with tempfile.TemporaryDirectory() as out:
        report_s = _time(lambda: evaluate(trials, out, progress=lambda m: None))
    lines = [
        f"## bench_smc: SMC learning and classification ({datetime.date.today().isoformat()})", "",
        f"Command: `python scripts/bench_smc.py {' '.join(sys.argv[1:] if argv is None else argv)}`  ",
        f"Machine: {machine()}  ",
        f"Data: {len(trials)} teleoperated trials (default scenario).", "",
        "| what | measured | target |", "|---|---|---|",
        f"| learn an SMC model (all episodes, 5 classifiers) | {learn_s:.2f} s | < 2 s |",
    ]
    for method, ms in classify_ms.items():
        target = "< 1 ms" if method == "lag0" else ""
        lines.append(f"| classify one '{model.classifier_episode}' episode, {method} "
                     f"(resample, smooth, normalize, decide) | {ms:.3f} ms | {target} |")
    lines += [f"| full default evaluation report (Tables 2-6, Figures 6-7, 50 splits) | "
              f"{report_s:.1f} s | < 60 s |", ""]
    emit(lines, args.write)
    return 0


def _time(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    sys.exit(main())
