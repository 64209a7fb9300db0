"""Simulated study episodes headless: episodes per second and the real-time factor.

One simulated participant (the adaptive user model) does each study task once in the ``ours``
condition, with the paper's 8-minute limit, in this process: the full episode (canal, robot and
scene, approach, run until the plan is done, measures). Run ``python benchmarks/bench_eval.py``;
prints one JSON object. ``canalsa eval --jobs N`` runs N such episodes at a time.
"""

from __future__ import annotations

import json
import time

from canalsa.evaluation import StudyConfig, condition_named, run_episode, study_design
from canalsa.tasks import TASKS


def run() -> dict:
    """Run one episode per task; returns a JSON-ready dictionary."""
    config = StudyConfig(tasks=TASKS, participants=1)
    specs = [spec for spec in study_design(config) if spec.condition == "ours"]
    for task in TASKS:
        condition_named("ours").canal(task)  # build the canals (and compile numba) before timing
    per_task = {}
    started = time.perf_counter()
    for spec in specs:
        result = run_episode(spec)
        per_task[spec.task] = {
            "simulated_s": round(result.simulated_seconds, 1),
            "wall_s": round(result.wall_seconds, 2),
            "build_s": round(result.wall_seconds - result.run_seconds, 2),
            "real_time_factor": round(result.real_time_factor, 1),
            "completed": bool(result.measures.completed),
        }
    wall = time.perf_counter() - started
    simulated = sum(task["simulated_s"] for task in per_task.values())
    return {
        "episodes": len(specs),
        "episodes_per_s": round(len(specs) / wall, 4),
        "real_time_factor_overall": round(simulated / wall, 1),
        "control_rate_hz": config.control_rate,
        "per_task": per_task,
    }


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
