"""Crash safety of the atomic save: SIGKILL a writer at random moments, many times.

A child process saves versions v0, v1, ... of a study with ``write_atomic`` as fast as it can
(the autosave path of the web app uses the same function). After each SIGKILL the file must
parse and equal one of the versions written, byte for byte: never a partial write. No
temporary file may be taken for the study.
"""

import os
import signal
import subprocess
import sys
import time

import numpy as np

from app.scenario import Scenario, load_scenario, scenario_to_json

WRITER = r"""
import sys
from pathlib import Path
from app.scenario import Scenario
from app.scenario.io import scenario_to_json, write_atomic
path = Path(sys.argv[1])
print("ready", flush=True)
i = 0
while True:
    write_atomic(path, scenario_to_json(Scenario(name=f"v{i}", description="x" * (i % 5000))))
    i += 1
"""


def _version(i: int) -> str:
    return scenario_to_json(Scenario(name=f"v{i}", description="x" * (i % 5000)))


def test_sigkill_during_saves_never_leaves_a_partial_study(tmp_path):
    path = tmp_path / "autosave.json"
    rng = np.random.default_rng(0)
    survived = 0
    for _ in range(12):
        proc = subprocess.Popen(
            [sys.executable, "-c", WRITER, str(path)],
            cwd=os.getcwd(),
            stdout=subprocess.PIPE,
            text=True,
        )
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
        time.sleep(float(rng.uniform(0.005, 0.15)))  # in the middle of the saves
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        if not path.exists():
            continue  # killed before the first save finished: nothing lost, nothing partial
        loaded = load_scenario(path).scenario
        index = int(loaded.name[1:])
        assert path.read_text() == _version(index)
        survived += 1
    assert survived >= 10
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "autosave.json"]
    # a kill can leave a temporary file behind; it is never the study itself and never read
    assert all(name.startswith(".autosave.json.") and name.endswith(".tmp") for name in leftovers)
