"""A person at the controls, played by a real browser: headless Chromium
(Debian's chromium + chromium-driver, driven by Selenium) opens the
`isac-smc interactive` page, presses the jog, motor-state and record keys,
and the test checks what the robot did and what was recorded.

No skip: if the browser cannot start, this fails (.ci/run installs it).
"""

from __future__ import annotations

import re
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from isac_drake.data.dataset import load_dataset

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
CHROME_FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync")
JOGS_UP = 4
STATES = ("servo", "approach", "stop", "grasp", "hold", "release")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


class Console:
    """`isac-smc interactive` in a subprocess, its output collected."""

    def __init__(self, out, port):
        self.lines: list[str] = []
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-m", "isac_drake.apps.cli", "interactive", "--out", str(out),
             "--port", str(port), "--category", "0"],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self):
        for line in self.proc.stdout:
            self.lines.append(line.rstrip())

    def wait_for(self, pattern, timeout=90.0) -> re.Match:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for line in self.lines:
                m = re.search(pattern, line)
                if m:
                    return m
            if self.proc.poll() is not None:
                break
            time.sleep(0.1)
        raise AssertionError(f"no {pattern!r} in the console's output:\n" + "\n".join(self.lines))

    def close(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()


@pytest.fixture
def browser(tmp_path):
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    options = Options()
    for flag in CHROME_FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={tmp_path / 'chromium-profile'}")
    options.binary_location = CHROMIUM
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


def _page_text(driver) -> str:
    return driver.execute_script("return document.body.innerText")


def _wait_page(driver, text, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if text in _page_text(driver):
            return
        time.sleep(0.1)
    raise AssertionError(f"the page never showed {text!r}; it shows:\n{_page_text(driver)[-600:]}")


@pytest.mark.e2e
def test_a_person_teleoperates_and_records_a_trial_in_the_browser(browser, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    out = tmp_path / "human"
    console = Console(out, _free_port())
    try:
        url = console.wait_for(r"Meshcat console: (http://\S+)").group(1)
        assert url.startswith("http://localhost:")
        browser.get(url)
        _wait_page(browser, "Record start/stop (Space)")  # the console's controls
        _wait_page(browser, "motor state: fixation")  # and its on-page status

        def press(key):
            ActionChains(browser).send_keys(key).perform()

        press(" ")
        _wait_page(browser, "● recording")
        console.wait_for(r"recording trial 1")
        for _ in range(JOGS_UP):
            press("r")  # z+ : up
            time.sleep(0.2)
        time.sleep(1.5)
        for k, state in enumerate(STATES, start=1):
            press(str(k))
            _wait_page(browser, f"motor state: {state}")
            time.sleep({"servo": 2.0, "approach": 3.0, "grasp": 2.0, "hold": 1.2}.get(state, 0.6))
        press(" ")
        console.wait_for(r"saved .*human_roll\+00_0000\.h5")
        _wait_page(browser, "not recording (1 saved)")
        assert "contact force [N]" in _page_text(browser)
        press(Keys.ESCAPE)
        assert console.proc.wait(30) == 0, "\n".join(console.lines)
    finally:
        console.close()

    (trial,) = load_dataset(out)  # a valid trial file, in a dataset with its manifest
    assert trial.category == 0 and trial.operator["human"] == 1.0
    # The motor events are exactly the presses, in order.
    assert [e.state for e in trial.motor_events] == ["fixation", *STATES]
    # The hand moved the way it was jogged: up, by about the four steps,
    # before the servo took it on.
    z = trial.signal("arm_z")
    servo = trial.motor_events[1].time
    before = z[trial.times < servo]
    assert before[-1] - before[0] == pytest.approx(JOGS_UP * 0.005, abs=0.006)
    x, y = trial.signal("arm_x")[trial.times < servo], trial.signal("arm_y")[trial.times < servo]
    assert abs(x[-1] - x[0]) < 0.004 and abs(y[-1] - y[0]) < 0.004
    assert np.all(np.isfinite(trial.signals))
