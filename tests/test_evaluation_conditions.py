"""The study's conditions as data, the paper's seats and the paper's Table I beside the simulation."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from canalsa.control import ControllerConfig
from canalsa.errors import ConfigError
from canalsa.evaluation import StudyConfig, study_design
from canalsa.evaluation.conditions import CONDITIONS, PAPER_CONDITIONS, StudyCondition, condition_named
from canalsa.evaluation.paper import PAPER_TABLE_I, paper_table
from canalsa.evaluation.simulated_study import PAPER_SEATS, task_canal
from canalsa.core.smoothing import classify_end, disk_intersections


def test_the_conditions_table_is_the_papers_design():
    assert PAPER_CONDITIONS == ("geosacs", "ours") and StudyConfig().conditions == PAPER_CONDITIONS
    table = {name: (c.mapping, c.smoothing, c.move_out, c.slow_zones, c.speed, c.clamped_at_radius, c.hand_aligned)
             for name, c in CONDITIONS.items()}  # fmt: skip
    assert table == {
        "geosacs": ("geosacs-axes", False, False, False, 0.06, True, (("painting", "far"),)),
        "ours": ("dynamic", True, True, False, 0.06, False, ()),
        "view-aligned": ("view-aligned", True, True, False, 0.06, False, ()),
    }


def test_condition_controller_settings():
    base = ControllerConfig()
    geosacs = condition_named("geosacs").controller_config()
    assert geosacs.overshoot == 0.0  # clamped at the radius: no moving out
    assert geosacs.end_zone_factor == geosacs.wide_zone_factor == geosacs.spread_zone_factor == 1.0
    assert geosacs.initial_speed == 0.06
    ours = condition_named("ours").controller_config()
    assert ours.overshoot == base.overshoot > 0.0
    slow = StudyCondition("slow", "dynamic", True, True, True, speed=0.05).controller_config()
    assert slow.initial_speed == 0.05 and 0.05 in slow.speed_levels
    assert (slow.end_zone_factor, slow.wide_zone_factor) == (base.end_zone_factor, base.wide_zone_factor)


def test_condition_canals():
    geosacs, ours = condition_named("geosacs"), condition_named("ours")
    relocation = task_canal("relocation")
    assert geosacs.canal("relocation") is relocation  # as GeoSACS builds it
    smoothed = ours.canal("relocation")
    assert "smoothing" in smoothed.provenance and "smoothing" not in relocation.provenance
    np.testing.assert_allclose(smoothed.centers, relocation.centers)
    assert abs(smoothed.tangents[0][2]) == pytest.approx(1.0)  # table end: exactly horizontal disks
    assert abs(relocation.tangents[0][2]) < 1.0 - 1e-6
    assert disk_intersections(ours.canal("painting")) == 0 < disk_intersections(task_canal("painting"))
    painting = geosacs.canal("painting")
    built = task_canal("painting")
    np.testing.assert_allclose(painting.tangents[-1], [*classify_end(built.tangents[-10:], built.centers[-10:]).tangent])
    assert abs(painting.tangents[-1][2]) < 1e-12  # the board's disks stand exactly vertical
    np.testing.assert_allclose(painting.tangents[:5], built.tangents[:5])  # the other end as built
    assert painting.provenance["hand_aligned_ends"] == {"far": "vertical-disk"}


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"mapping": "magic"}, "magic"),
        ({"speed": 0.0}, "speed"),
        ({"smoothing": 1}, "smoothing"),
        ({"hand_aligned": (("painting", "middle"),), "smoothing": False}, "middle"),
        ({"hand_aligned": (("painting", "far"),)}, "smoothed"),
    ],
)
def test_bad_conditions_are_refused(changes, match):
    fields = {"name": "x", "mapping": "dynamic", "smoothing": True, "move_out": True, "slow_zones": False}
    with pytest.raises(ConfigError, match=match):
        StudyCondition(**{**fields, **changes})
    with pytest.raises(ConfigError, match="unknown condition"):
        condition_named("fixed-but-better")


def test_seats_are_the_papers_and_can_be_overridden():
    assert PAPER_SEATS == {"relocation": "front", "painting": "rear", "laundry": "left"}
    specs = study_design(StudyConfig(participants=1))
    assert {s.task: s.view for s in specs} == PAPER_SEATS
    moved = study_design(StudyConfig(participants=1, seats={"painting": "front"}))
    assert {s.task: s.view for s in moved} == {**PAPER_SEATS, "painting": "front"}
    everyone = study_design(StudyConfig(participants=1, seats={"painting": "front"}, view="right"))
    assert {s.view for s in everyone} == {"right"}
    assert StudyConfig(time_limit=480.0).time_limit == 480.0


def _result(task, condition, **measures):
    return SimpleNamespace(spec=SimpleNamespace(task=task, condition=condition), measures=SimpleNamespace(**measures))


def test_paper_table_prints_the_paper_beside_the_simulation_with_errors():
    results = [
        _result("relocation", "geosacs", completion_time=250.0, polled_correction_time=70.0, success=2.0),
        _result("relocation", "geosacs", completion_time=270.0, polled_correction_time=60.0, success=3.0),
        _result("relocation", "ours", completion_time=200.0, polled_correction_time=50.0, success=3.0),
        _result("relocation", "ours", completion_time=220.0, polled_correction_time=50.0, success=3.0),
    ]
    text = paper_table(results, ("geosacs", "ours"))
    lines = text.splitlines()
    assert len(lines) == 2 + 3  # header, rule, relocation's three measures (no laundry simulated)
    assert lines[2] == ("| relocation | completion time (s) | 259.02 ± 71.05 | 260.00 ± 14.14 | +0.98 (+0 %) "
                        "| 220.45 ± 36.60 | 210.00 ± 14.14 | -10.45 (-5 %) |")  # fmt: skip
    assert "| objects placed (of 3) | 2.55 ± 0.58 | 2.50 ± 0.71 |" in lines[4]
    # the paper's correction time is compared with the simulation's, polled as the authors' node did
    assert lines[3].startswith("| relocation | correction time (s, polled as GeoSACS) | 69.29 ± 52.94 | 65.00 ± 7.07 |")
    assert paper_table(results, ("view-aligned", "ours")).count("paper geosacs") == 0
    assert paper_table([_result("painting", "ours", completion_time=1.0)], ("geosacs", "ours")) == ""
    assert math.isclose(PAPER_TABLE_I["laundry", "success"]["ours"].mean, 9.26)


def test_the_eval_command_defaults_to_the_participants_calibrated_on_the_paper():
    import inspect

    from canalsa.evaluation.cli import eval_command
    from canalsa.users import POPULATIONS
    from canalsa.vocabulary import PAPER_POPULATION

    assert PAPER_POPULATION in POPULATIONS and POPULATIONS[PAPER_POPULATION].name == "paper-geosacs-fit"
    assert inspect.signature(eval_command).parameters["population"].default.default == PAPER_POPULATION

