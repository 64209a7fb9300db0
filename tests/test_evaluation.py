"""The simulated comparative study: design, measures, parallel episodes, and ``canalsa eval``."""

from __future__ import annotations

import csv
import itertools
import re
from collections import Counter

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from canalsa.control import ControllerState, Intent
from canalsa.errors import ConfigError
from canalsa.evaluation import (
    MEASURES,
    RECORDED,
    StudyConfig,
    WrongDirectionMeter,
    condition_orders,
    dice_similarity,
    run_study,
    study_design,
)
from canalsa.evaluation.cli import eval_command
from canalsa.core.mapping import MappedAxes


# --- design ---------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_williams_orders_balance_positions_and_successions(n):
    conditions = [f"c{k}" for k in range(n)]
    orders = condition_orders(conditions)
    assert len(orders) == (n if n % 2 == 0 else 2 * n)
    assert all(sorted(order) == conditions for order in orders)
    for position in range(n):
        assert Counter(order[position] for order in orders) == Counter({c: len(orders) // n for c in conditions})
    successions = Counter(pair for order in orders for pair in zip(order, order[1:]))
    assert set(successions) == set(itertools.permutations(conditions, 2))
    assert len(set(successions.values())) == 1


def test_design_is_within_subjects_paired_and_counterbalanced():
    config = StudyConfig(tasks=("relocation", "laundry"), conditions=("geosacs", "ours", "view-aligned"), participants=6)
    specs = study_design(config)
    assert len(specs) == 6 * 3 * 2
    by_participant = {}
    for spec in specs:
        by_participant.setdefault(spec.participant_id, []).append(spec)
    first_conditions = Counter(episodes[0].condition for episodes in by_participant.values())
    assert first_conditions == Counter({"geosacs": 2, "ours": 2, "view-aligned": 2})
    for episodes in by_participant.values():
        assert [e.order for e in episodes] == list(range(6))
        assert episodes[0].progress == 0.0 and episodes[-1].progress == 1.0
        assert {(e.condition, e.task) for e in episodes} == set(itertools.product(config.conditions, config.tasks))
        assert {e.task: e.view for e in episodes} == {"relocation": "front", "laundry": "left"}  # the paper's seats
        for task in config.tasks:
            assert len({e.layout_seed for e in episodes if e.task == task}) == 1  # same layout in every condition
    assert len({s.layout_seed for s in specs if s.task == "relocation"}) == 6
    assert study_design(config) == specs


def test_mixed_population_alternates_user_models():
    specs = study_design(StudyConfig(tasks=("relocation",), participants=4, user_model="mixed"))
    models = {s.participant_id: s.user_model for s in specs}
    assert models == {"P01": "expectation", "P02": "adaptive", "P03": "expectation", "P04": "adaptive"}


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"tasks": ("cooking",)}, "cooking"),
        ({"conditions": ("ours",)}, "at least two"),
        ({"conditions": ("geosacs", "magic")}, "magic"),
        ({"conditions": ("ours", "ours")}, "at least two"),
        ({"seats": {"painting": "above"}}, "above"),
        ({"seats": {"cooking": "front"}}, "cooking"),
        ({"population": "robots"}, "robots"),
        ({"participants": 0}, "participants"),
        ({"time_limit": -1.0}, "time_limit"),
        ({"user_model": "oracle"}, "oracle"),
        ({"view": "above"}, "above"),
    ],
)
def test_study_config_refuses_bad_values(changes, match):
    with pytest.raises(ConfigError, match=match):
        StudyConfig(**changes)


def test_run_study_refuses_a_bad_number_of_jobs():
    with pytest.raises(ConfigError, match="jobs"):
        run_study([], jobs=0)


# --- measures -------------------------------------------------------------------------------
def test_dice_similarity_by_hand():
    blank = np.full((4, 4), -1, dtype=np.int8)
    painted, intended = blank.copy(), blank.copy()
    painted[0, :3] = 0  # 3 pixels of colour 0
    intended[0, 1:] = 0  # 3 pixels, 2 shared
    intended[1, 0] = 1  # 1 pixel of colour 1, not painted
    assert dice_similarity(painted, intended) == pytest.approx(2 * 2 / (3 + 4))
    assert dice_similarity(intended, intended) == 1.0
    assert dice_similarity(blank, blank) == 1.0
    wrong_colour = np.where(intended >= 0, 2, -1).astype(np.int8)
    assert dice_similarity(wrong_colour, intended) == 0.0
    with pytest.raises(ValueError):
        dice_similarity(blank, blank[:2])


class _FakeUser:
    """Pushes a fixed stick and wants to go along world +y."""

    def __init__(self, stick):
        self.stick = stick
        self.wanted = np.array([0.0, 1.0, 0.0])
        self.observed = 0

    def poll(self, now):
        return Intent(stick=self.stick)

    def observe(self, command):
        self.observed += 1


class _FakeCommand:
    def __init__(self, state=ControllerState.CORRECTING):
        self.state = state
        self.mapped_axes = MappedAxes((0.0, 1.0, 0.0), 1.0, (1.0, 0.0, 0.0), 1.0, "fixed")


@pytest.mark.parametrize(
    "stick, state, wrong",
    [
        ((1.0, 0.0), ControllerState.CORRECTING, 0.0),  # right drives +y: wanted
        ((-1.0, 0.0), ControllerState.CORRECTING, 0.5),  # -y: opposite
        ((-0.3, 1.0), ControllerState.CORRECTING, 0.5),  # mostly sideways, a bit backwards: > 90 degrees
        ((0.3, 1.0), ControllerState.CORRECTING, 0.0),  # < 90 degrees
        ((-1.0, 0.0), ControllerState.RUNNING, 0.0),  # not correcting: the stick moves nothing
    ],
)
def test_wrong_direction_meter_counts_pushes_more_than_90_degrees_off(stick, state, wrong):
    user = _FakeUser(stick)
    meter = WrongDirectionMeter(user, dt=0.01)
    for _ in range(50):
        meter.poll(0.0)
        meter.observe(_FakeCommand(state))
    assert meter.wrong_time == pytest.approx(wrong)
    assert user.observed == 50


# --- episodes in processes, and the command -------------------------------------------------
def test_parallel_episodes_give_the_same_results_as_one_process():
    config = StudyConfig(tasks=("relocation", "painting"), participants=1, time_limit=8.0)
    specs = study_design(config)[:2]
    alone = run_study(specs, jobs=1)
    seen = []
    parallel = run_study(specs, jobs=2, on_result=seen.append)
    assert len(seen) == 2
    assert [r.spec for r in parallel] == specs
    assert [r.measures for r in parallel] == [r.measures for r in alone]
    for result in alone:
        assert result.simulated_seconds == pytest.approx(8.0, abs=0.02)
        assert result.measures.completed == 0 and result.measures.completion_time == 8.0
        assert result.measures.presses >= 1
        assert 0.0 < result.run_seconds <= result.wall_seconds  # speed: benchmarks/bench_eval.py
    painting = next(r for r in alone if r.spec.task == "painting")
    assert painting.measures.success == 0.0  # nothing painted yet after 8 s


def _read_csv(path):
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def test_eval_command_writes_results_report_and_plots(tmp_path):
    app = typer.Typer()
    app.command("eval")(eval_command)
    app.callback()(lambda: None)
    out = tmp_path / "eval"
    arguments = ["eval", "--participants", "2", "--task", "relocation", "--time-limit", "20", "--output", str(out)]
    result = CliRunner().invoke(app, arguments)
    assert result.exit_code == 0, result.output
    assert "real time" in result.output
    rows = _read_csv(out / "results.csv")
    assert [(r["participant"], r["condition"], r["task"]) for r in rows] == [
        ("P01", "geosacs", "relocation"),
        ("P01", "ours", "relocation"),
        ("P02", "ours", "relocation"),
        ("P02", "geosacs", "relocation"),
    ]
    assert list(rows[0]) == ["participant", "condition", "task", *MEASURES, *RECORDED]
    for row in rows:
        assert float(row["completion_time"]) <= 20.0
        assert 0.0 <= float(row["correction_share"]) <= 1.0
        assert float(row["wrong_direction_time"]) <= float(row["correction_time"]) + 1e-9
        assert 0 <= float(row["success"]) <= 3
    report = (out / "report.md").read_text()
    assert "## Table I (simulated)" in report
    for label in ("completion time (s)", "correction share", "objects placed (of 3)", "wrong-direction time (s)",
                  "excursions out of the canal"):  # fmt: skip
        assert f"| relocation | {label} |" in report
    assert "| geosacs | " in report and "real time" in report
    assert re.search(r"- Machine: \d+ CPUs, load average (\d+\.\d / \d+\.\d / \d+\.\d|unknown)", report)
    assert "## The paper's Table I beside the simulation" in report
    assert "| relocation | completion time (s) | 259.02 ± 71.05 |" in report
    for name in ("episodes.csv", "participants.csv", "comparison.md", "comparison.csv", "boxplots_relocation.png",
                 "alignment_relocation.png"):  # fmt: skip
        assert (out / name).stat().st_size > 0
    assert len(_read_csv(out / "participants.csv")) == 2


@pytest.mark.ray
def test_ray_gives_the_same_results_as_the_process_pool():
    """A tiny study on a local Ray (slow: starting Ray takes tens of seconds; marker ``ray``)."""
    pytest.importorskip("ray")
    config = StudyConfig(tasks=("relocation",), participants=1, time_limit=5.0)
    specs = study_design(config)
    pool = run_study(specs, jobs=2)
    seen = []
    on_ray = run_study(specs, jobs=2, on_result=seen.append, cluster="local")
    assert len(seen) == len(specs) == 2
    assert [r.spec for r in on_ray] == specs
    assert [r.measures for r in on_ray] == [r.measures for r in pool]
    assert [r.simulated_seconds for r in on_ray] == [r.simulated_seconds for r in pool]
