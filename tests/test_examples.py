"""The scripts in examples/ run and do what their docstrings say."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from canalsa import Canal, build_canal, bundled_demonstrations, mapping_from_name

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _run(script: str, *args: str) -> str:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    result = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True, text=True, env=env,
                            timeout=600)  # fmt: skip
    assert result.returncode == 0, result.stderr
    return result.stdout


def _module(script: str):
    spec = importlib.util.spec_from_file_location(Path(script).stem, EXAMPLES / script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_is_tested():
    tested = {"build_and_inspect_canal.py", "drive_the_controller.py", "custom_robot.py", "custom_mapping.py",
              "reach_past_the_edge.py"}  # fmt: skip
    assert {path.name for path in EXAMPLES.glob("*.py")} == tested


def test_build_and_inspect_saves_a_canal_that_loads(tmp_path):
    out = tmp_path / "canal.npz"
    stdout = _run("build_and_inspect_canal.py", "--out", str(out))
    assert "same directrix = True" in stdout and "rho = 0.60" in stdout
    assert Canal.load(out).n_disks > 10


def test_driving_the_controller_corrects_resumes_and_stops():
    stdout = _run("drive_the_controller.py")
    states = [line.split()[4] for line in stdout.splitlines() if line.startswith("t =")]
    assert states[0] == "running" and "correcting" in states
    assert states[states.index("correcting") :].count("running") >= 1  # resumes after the correction
    assert stdout.strip().endswith("final state: stopped")


def test_a_custom_robot_goes_there_and_back_under_the_runner():
    stdout = _run("custom_robot.py")
    assert "back at the start = True" in stdout


def test_a_custom_mapping_inverts_stick_forward():
    example = _module("custom_mapping.py")
    canal = build_canal(bundled_demonstrations("relocation"))
    dynamic = example.push_forward(canal, mapping_from_name("dynamic"))
    flight = example.push_forward(canal, example.FlightStickMapping())
    assert np.linalg.norm(dynamic) > 0.005
    np.testing.assert_allclose(flight @ dynamic / (dynamic @ dynamic), -1.0, atol=0.1)


def test_reaching_past_the_edge_goes_out_and_glides_back_in():
    stdout = _run("reach_past_the_edge.py")
    outside = [float(line.split("by")[1].split("cm")[0]) for line in stdout.splitlines() if line.startswith("t =")]
    assert max(outside) > 6.0 and outside[-1] == 0.0  # well beyond the elastic 3 cm, and back inside
    assert "reaches = 1" in stdout and stdout.strip().endswith("final state: stopped, inside the canal = True")
