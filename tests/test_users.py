"""Simulated users: sampled participants, perception, beliefs, learning, and closed-loop reaching."""

from __future__ import annotations

import dataclasses

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.core.build import canal_from_directrix
from canalsa.control import SharedController
from canalsa.errors import ConfigError
from canalsa.core.geometry import normalize
from canalsa.core.mapping import MappedAxes, ViewFrame, mapping_from_name
from canalsa.tasks import painting
from canalsa.users import (
    PARAMETER_RANGES,
    STICK_HYPOTHESES,
    ExpectationModel,
    Grasp,
    Hand,
    Participant,
    Perception,
    Press,
    RecursiveLeastSquares,
    Release,
    SimulatedUser,
    Travel,
    belief_axes,
    disk_context,
    make_model,
    reach_plan,
    sample_participant,
    sample_participants,
    task_plan,
)
from canalsa.users.motor import SMALLEST_PUSH
from canalsa.users.goals import intended_drawing, intended_labels, laundry_plan, painting_plan, relocation_plan

VIEW = ViewFrame.front()

#: Targets on the start disk of the straight test canal, visited in turn (metres).
TARGETS = np.array([[0.45, 0.02, 0.30], [0.43, -0.01, 0.30], [0.47, 0.0, 0.30], [0.45, 0.03, 0.30]])


class Rotated90:
    """The user's expected directions turned by 90 degrees in the disk plane: right drives forward."""

    name = "rotated-90"

    def __init__(self) -> None:
        self._expected = mapping_from_name("view-aligned")

    def reset(self) -> None:
        """No state."""

    def map(self, center, tangent, x_axis, y_axis, view):
        axes = self._expected.map(center, tangent, x_axis, y_axis, view)
        return MappedAxes(axes.forward_direction, 1.0, -axes.right_direction, 1.0, "view-aligned")


@pytest.fixture(scope="module")
def straight_canal():
    """A straight vertical canal in front of the user: its disks are horizontal, radius 5 cm."""
    z = np.linspace(0.3, 0.6, 61)
    return canal_from_directrix(np.c_[np.full_like(z, 0.45), np.zeros_like(z), z], 0.05)


def reach_targets(canal, mapping, model: str, participant: Participant, limit: float = 60.0):
    """Run a user through :data:`TARGETS` with the controller alone at 100 Hz; returns (user, command)."""
    controller = SharedController(canal, mapping, VIEW)
    user = SimulatedUser(participant, make_model(model, participant), Perception(canal, VIEW, participant.reaction_time),
                         reach_plan(TARGETS))  # fmt: skip
    command = None
    for _ in range(int(limit * 100)):
        command = controller.tick(0.01, user.poll(controller.time))
        user.observe(command)
        if user.finished:
            break
    return user, command


# --- participants ---------------------------------------------------------------------------
def test_spread_widens_the_differences_between_participants_around_the_same_middles():
    from canalsa.users import Population

    base = sample_participants(20, seed=2)
    wide = sample_participants(20, seed=2, population=Population("wide", spread=2.0))
    narrow = sample_participants(20, seed=2, population=Population("narrow", spread=0.5))
    for name, (low, high) in PARAMETER_RANGES.items():
        middle = 0.5 * (low + high)
        b, w, n = (np.array([getattr(p, name) for p in people]) for people in (base, wide, narrow))
        np.testing.assert_allclose(n - middle, 0.5 * (b - middle), atol=1e-12, err_msg=name)
        assert np.all(np.abs(w - middle) <= 2.0 * np.abs(b - middle) + 1e-12), name
        assert np.std(w) > 1.2 * np.std(b) or name in ("max_deflection", "notice_angle"), name  # clipped at hard limits
    for p in wide:  # still valid people
        assert 0.0 <= p.deadzone < p.max_deflection <= 1.0 and 0.0 < p.forgetting < 1.0 and p.reaction_time > 0.0


def test_sampling_is_deterministic_per_seed_and_independent_of_the_count():
    assert sample_participants(5, seed=3) == sample_participants(5, seed=3)
    assert sample_participants(8, seed=3)[:5] == sample_participants(5, seed=3)
    assert sample_participant(2, seed=3) == sample_participants(5, seed=3)[2]
    assert sample_participants(5, seed=3) != sample_participants(5, seed=4)


def test_sampled_parameters_lie_in_their_ranges_and_differ_between_participants():
    people = sample_participants(20, seed=0)
    for name, (low, high) in PARAMETER_RANGES.items():
        values = np.array([getattr(p, name) for p in people])
        assert np.all((values >= low) & (values <= high)), name
        assert np.ptp(values) > 0.2 * (high - low), name
    assert {p.guess_sign for p in people} == {1.0, -1.0}
    assert [p.number for p in people] == list(range(20))


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_sampling_refuses_a_bad_count(bad):
    with pytest.raises(ConfigError):
        sample_participants(bad)


@pytest.mark.parametrize("field, value", [("deadzone", 1.2), ("max_deflection", 0.05), ("forgetting", 0.0),
                                          ("reaction_time", 0.0), ("guess_sign", 0.5), ("tolerance", math.nan)])
def test_participant_refuses_values_out_of_range(field, value):
    with pytest.raises(ConfigError, match=field):
        replace(Participant(0, 0), **{field: value})


def test_practice_shortens_decisions_over_the_session():
    p = Participant(0, 0, decision_time=1.0, practice=0.25)
    assert p.decision_time_at(0.0) == 1.0
    assert p.decision_time_at(1.0) == pytest.approx(0.75)
    assert p.decision_time_at(2.0) == pytest.approx(0.75)


# --- perception and belief ------------------------------------------------------------------
def test_view_frame_components_and_disk_context():
    canal = canal_from_directrix(np.c_[np.full(11, 0.45), np.zeros(11), np.linspace(0.3, 0.4, 11)], 0.02)
    eyes = Perception(canal, VIEW, 0.25)
    # The user at (1, 0, 0) faces -x: their right is +y, forward -x.
    assert np.allclose(eyes.to_view([0.45, 0.1, 0.5]), [0.1, 0.55, 0.5])
    assert np.allclose(eyes.direction_to_world(eyes.direction_to_view([0.3, -0.2, 0.1])), [0.3, -0.2, 0.1])
    assert disk_context(np.array([0.0, 0.0, 1.0])) == "horizontal"
    assert disk_context(np.array([0.0, 1.0, 0.0])) == "vertical"


def test_perception_is_late_by_the_reaction_time(straight_canal):
    controller = SharedController(straight_canal, mapping_from_name("view-aligned"), VIEW)
    eyes = Perception(straight_canal, VIEW, reaction_time=0.2)
    from canalsa.control import Intent

    controller.tick(0.01, Intent(start=True))
    for _ in range(100):
        eyes.see(controller.tick(0.01, Intent()))
    late, now = eyes.delayed(), eyes.latest()
    assert now.time == pytest.approx(1.01)
    assert late.time == pytest.approx(0.81)
    assert now.position[2] > late.position[2]  # running up the canal: what is seen lags behind


def test_belief_on_horizontal_facing_and_sideways_disks():
    up, forward, right = np.eye(3)[2], np.eye(3)[1], np.eye(3)[0]
    assert np.allclose(belief_axes(up, "horizontal"), np.column_stack([right, forward]))
    assert np.allclose(belief_axes(forward, "vertical"), np.column_stack([right, up]))
    # A disk facing the user's right: "right" is along the normal, the participant guesses.
    guessed = belief_axes(right, "vertical", guess_sign=-1.0)
    assert np.allclose(guessed[:, 1], up)
    assert np.allclose(np.abs(guessed[:, 0]), forward)
    assert not np.allclose(guessed[:, 0], belief_axes(right, "vertical", guess_sign=1.0)[:, 0])


@settings(max_examples=60, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1), st.sampled_from(["horizontal", "vertical"]))
def test_belief_directions_are_unit_distinct_and_on_the_disk(x, y, z, context):
    normal = normalize(np.array([x, y, z]))
    if np.linalg.norm(normal) == 0.0:
        return
    axes = belief_axes(normal, context)
    assert np.allclose(np.linalg.norm(axes, axis=0), 1.0)
    assert np.allclose(normal @ axes, 0.0, atol=1e-9)
    assert np.linalg.norm(np.cross(axes[:, 0], axes[:, 1])) > 0.25


def test_stick_hypotheses_are_the_eight_signed_permutations():
    keys = {tuple(h.astype(int).ravel()) for h in STICK_HYPOTHESES}
    assert len(keys) == 8
    for h in STICK_HYPOTHESES:
        assert np.allclose(h @ h.T, np.eye(2))
        assert np.count_nonzero(h) == 2


def test_expectation_model_tries_every_hypothesis_once_then_starts_over():
    model = ExpectationModel(sample_participant(0, 1))
    seen = [model.hypothesis("horizontal", 0.0)]
    for _ in range(7):
        model.noticed_wrong("horizontal", 1.0)
        seen.append(model.hypothesis("horizontal", 1.0))
    assert sorted(seen) == list(range(8)) and seen[0] == 0
    assert model.hypothesis("vertical", 1.0) == 0  # each kind of disk has its own trials


def test_expectation_model_forgets_what_worked_after_its_memory_time():
    participant = replace(sample_participant(0, 1), memory_time=10.0)
    model = ExpectationModel(participant)
    model.noticed_wrong("horizontal", 0.0)
    found = model.hypothesis("horizontal", 0.0)
    model.confirmed("horizontal", 1.0)
    assert found != 0 and model.hypothesis("horizontal", 10.5) == found
    assert model.hypothesis("horizontal", 11.5) == 0


def test_recursive_least_squares_learns_a_consistent_map_and_cannot_learn_one_that_keeps_changing():
    rng = np.random.default_rng(0)
    truth = 0.03 * np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # rotated by 90 degrees
    prior = 0.03 * np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    consistent, changing = RecursiveLeastSquares(prior, 0.94), RecursiveLeastSquares(prior, 0.94)
    for k in range(120):
        u = normalize(rng.normal(size=2))
        consistent.update(u, truth.T @ u)
        changing.update(u, (truth if k % 2 else -truth).T @ u)
    assert np.allclose(consistent.theta, truth, atol=1e-4)
    assert np.linalg.norm(changing.theta - truth) > 0.01


def test_hand_pushes_between_the_deadzone_and_the_maximum():
    quiet = replace(sample_participant(0, 0), direction_noise=0.0, magnitude_noise=0.0, deadzone=0.2, max_deflection=0.8)
    hand = Hand(quiet, np.random.default_rng(0))
    full = hand.push(np.array([1.0, 0.0]), 1.0, 0.05)
    assert full[0] == pytest.approx((0.8 - 0.2) / 0.8) and full[1] == 0.0
    gentle = np.hypot(*hand.push(np.array([0.0, -1.0]), 0.0, 0.05))
    assert 0.0 < gentle < 0.2
    noisy = Hand(sample_participant(0, 0), np.random.default_rng(1))
    pushes = np.array([noisy.push(np.array([0.6, 0.8]), 1.0, 0.05) for _ in range(200)])
    assert np.all(np.hypot(*pushes.T) <= 1.0)
    angles = np.arctan2(pushes[:, 1], pushes[:, 0]) - math.atan2(0.8, 0.6)
    assert 0.0 < np.std(angles) < 0.5


# --- plans --------------------------------------------------------------------------------
def test_pick_and_place_plans_have_one_cycle_per_object():
    relocation = relocation_plan(np.zeros((3, 3)))
    laundry = laundry_plan(np.zeros((5, 3)))
    assert len(relocation.cycles) == 4 and len(laundry.cycles) == 6
    assert relocation.cycles[0] == (Press(("start", "reverse")),)
    first = relocation.cycles[1]
    assert isinstance(first[0], Grasp) and isinstance(first[2], Travel) and isinstance(first[3], Release)
    assert first[-1] == Travel("start")
    assert not any(isinstance(step, Travel) for step in relocation.cycles[-1][4:])  # no trip back at the end
    assert len(first[0].reach.options) == 3 and len(first[3].reach.options) == 3


def test_intended_drawing_is_within_reach_and_rasterises_in_three_colours():
    center = np.array([painting.SHEET.center[0], 0.0, 0.65])
    drawing = intended_drawing(np.random.default_rng(5), center)
    assert [s.colour for s in drawing] == [0, 1, 2]
    for stroke in drawing:
        for point in (stroke.start, stroke.end):
            assert point[0] == pytest.approx(center[0])
            assert np.linalg.norm(np.asarray(point) - center) < 0.02
        assert 0.016 <= np.linalg.norm(np.subtract(stroke.end, stroke.start)) <= 0.024
    labels = intended_labels(drawing)
    assert set(np.unique(labels)) == {-1, 0, 1, 2}
    assert labels.shape == painting.PaintCanvas(painting.SHEET, [(0, 0, 0)]).labels.shape


def test_painting_plan_uses_the_participants_own_drawing(straight_canal):
    brushes = painting.POT_SLOTS
    one = task_plan("painting", straight_canal, brushes, sample_participant(0, 0))
    again = task_plan("painting", straight_canal, brushes, sample_participant(0, 0))
    other = painting_plan(brushes, straight_canal, sample_participant(1, 0).rng(1))
    assert one.drawing == again.drawing and one.drawing != other.drawing
    assert len(one.cycles) == 4


# --- closed loop on a straight canal ---------------------------------------------------------
def test_users_reach_targets_quickly_with_an_expected_mapping(straight_canal):
    for model in ("expectation", "adaptive"):
        for number in range(3):
            participant = sample_participant(number, 0)
            user, command = reach_targets(straight_canal, mapping_from_name("view-aligned"), model, participant)
            assert user.finished and user.finish_time < 12.0 + len(TARGETS) * participant.think_time
            assert user.notices == 0
            assert all(r.how == "reached" for r in user.reaches)
            assert np.linalg.norm(np.asarray(command.position)[:2] - TARGETS[-1, :2]) < participant.tolerance + 0.003


def test_a_participant_stops_to_think_before_each_correction(straight_canal):
    base = sample_participant(0, 0)
    quick, slow = (dataclasses.replace(base, think_time=t) for t in (0.0, 2.0))
    quick_user, _ = reach_targets(straight_canal, mapping_from_name("view-aligned"), "adaptive", quick)
    slow_user, _ = reach_targets(straight_canal, mapping_from_name("view-aligned"), "adaptive", slow)
    assert quick_user.finished and slow_user.finished
    # one pause per target, before its correction starts
    extra = slow_user.finish_time - quick_user.finish_time
    assert len(TARGETS) * 2.0 - 1.0 < extra < len(TARGETS) * 2.0 + 1.0
    assert slow_user.reaches[0].start - slow_user.start_time >= 2.0 - 1e-9
    assert quick_user.reaches[0].start - quick_user.start_time < 0.5


def test_noticing_wrong_directions_does_not_restart_the_stall_clock(straight_canal):
    # The stick's effect is reversed every 0.4 s: every push goes wrong sooner or later, the
    # participant notices again and again, and must still give up on a goal after stall_time of
    # trying (before, each notice restarted the clock and the participant tried for ever).
    participant = dataclasses.replace(sample_participant(1, 0), stall_time=2.0, think_time=0.5)
    controller = SharedController(straight_canal, mapping_from_name("view-aligned"), VIEW)
    user = SimulatedUser(participant, make_model("expectation", participant),
                         Perception(straight_canal, VIEW, participant.reaction_time), reach_plan(TARGETS))  # fmt: skip
    for tick in range(12_000):
        intent = user.poll(controller.time)
        if (tick // 40) % 2:
            intent = dataclasses.replace(intent, stick=(-intent.stick[0], -intent.stick[1]))
        user.observe(controller.tick(0.01, intent))
        if user.finished:
            break
    assert user.notices >= len(TARGETS)
    assert user.finished
    for reach in user.reaches:
        # trying for stall_time without progress, plus the pauses after each noticed wrong direction
        assert reach.end - reach.start < 20.0


def test_a_rotated_mapping_slows_the_expectation_user_and_the_adaptive_user_recovers(straight_canal):
    times = {}
    for label, mapping in (("expected", lambda: mapping_from_name("view-aligned")), ("rotated", Rotated90)):
        for model in ("expectation", "adaptive"):
            runs = [reach_targets(straight_canal, mapping(), model, sample_participant(k, 0))[0] for k in range(5)]
            assert all(user.finished for user in runs)
            # without the pauses to think before each target, which every mapping costs the same
            times[label, model] = np.mean([user.finish_time - len(TARGETS) * user.participant.think_time for user in runs])
            if label == "rotated":
                assert all(user.notices > 0 for user in runs)
    assert times["rotated", "expectation"] > 1.3 * times["expected", "expectation"]
    assert times["rotated", "adaptive"] < times["rotated", "expectation"]
    assert times["rotated", "adaptive"] < 1.5 * times["expected", "adaptive"]


def test_populations_stretch_the_same_people():
    from canalsa.users import POPULATIONS, Population, sample_participant, sample_participants

    base = sample_participants(3, seed=5)
    assert base == tuple(sample_participant(k, 5) for k in range(3))  # "default" changes nothing
    slow = Population("slow", reaction=2.0, noise=0.5, trial_and_error=3.0, learning=2.0)
    stretched = sample_participants(3, seed=5, population=slow)
    for p, q in zip(base, stretched):
        assert q.number == p.number and q.guess_sign == p.guess_sign
        assert q.reaction_time == pytest.approx(2 * p.reaction_time) and q.decision_time == pytest.approx(2 * p.decision_time)
        assert q.direction_noise == pytest.approx(0.5 * p.direction_noise)
        assert q.stall_time == pytest.approx(3 * p.stall_time) and q.hesitation == pytest.approx(1.5)
        assert 1 - q.forgetting == pytest.approx(2 * (1 - p.forgetting)) and q.memory_time == pytest.approx(p.memory_time / 2)
    paused = sample_participants(3, seed=5, population=Population("p", pause=3.0))
    assert all(q.think_time == pytest.approx(3 * p.think_time) for p, q in zip(base, paused))
    assert "default" in POPULATIONS
    with pytest.raises(ConfigError, match="spread"):
        Population("bad", spread=3.0)
    with pytest.raises(ConfigError, match="reaction"):
        Population("bad", reaction=0.0)
    with pytest.raises(ConfigError, match="unknown population"):
        sample_participants(1, population="martians")


# --- care: the careful approach and the gentle re-aim ------------------------------------------
def _correction_time(user) -> float:
    """Time the participant spent correcting towards the targets, s."""
    return sum(reach.end - reach.start for reach in user.reaches)


def test_care_lengthens_the_corrections_monotonically_and_still_reaches(straight_canal):
    from canalsa.users import Population

    base = sample_participant(2, 0)
    times = []
    for care in (1.0, 2.0, 4.0):
        participant = Population("careful", care=care).apply(base)
        assert participant.approach_radius == pytest.approx(care * base.approach_radius)
        assert participant.reaim_push == pytest.approx(min(1.0, 1.0 / care))
        user, _ = reach_targets(straight_canal, mapping_from_name("view-aligned"), "adaptive", participant, limit=120.0)
        assert user.finished and all(r.how == "reached" for r in user.reaches)
        times.append(_correction_time(user))
    assert times[0] < times[1] < times[2]
    assert times[2] > 1.5 * times[0]  # a real slow-down, not noise


def test_after_noticing_a_wrong_direction_the_participant_re_aims_gently(straight_canal):
    participant = dataclasses.replace(sample_participant(0, 0), reaim_push=0.1, magnitude_noise=0.0, think_time=0.2)
    controller = SharedController(straight_canal, Rotated90(), VIEW)
    user = SimulatedUser(participant, make_model("expectation", participant),
                         Perception(straight_canal, VIEW, participant.reaction_time), reach_plan(TARGETS))  # fmt: skip
    # the largest stick a push of size reaim_push gives (Hand.push, without magnitude noise)
    size = SMALLEST_PUSH + (1.0 - SMALLEST_PUSH) * participant.reaim_push
    dz = participant.deadzone
    gentle = ((dz + (participant.max_deflection - dz) * size) - dz) / (1.0 - dz)
    after_notice, before_notice, notices = [], [], 0
    for _ in range(6_000):
        intent = user.poll(controller.time)
        magnitude = math.hypot(*intent.stick)
        if magnitude > 0.0:
            (after_notice if notices and len(after_notice) < 10 * notices else before_notice).append(magnitude)
        user.observe(controller.tick(0.01, intent))
        notices = user.notices
        if user.finished:
            break
    assert user.finished and notices > 0
    assert max(after_notice) <= gentle + 1e-9  # the first pushes after each notice: gentle
    assert max(before_notice) > 2.0 * gentle  # the others may be firm


@settings(max_examples=60, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-1.0, 3.0), st.floats(0.0, 1.0), st.integers(0, 30),
       st.sampled_from([1.0, 2.5]), st.sampled_from([0.5, 1.0, 6.0]))  # fmt: skip
def test_pushes_stay_in_the_unit_disk_and_finite(angle, size, dt, number, spread, care):
    from canalsa.users import Population

    participant = Population("extreme", noise=3.0, spread=spread, care=care).apply(sample_participant(number, 3))
    hand = Hand(participant, participant.rng(4))
    for _ in range(5):
        stick = hand.push(np.array([math.cos(angle), math.sin(angle)]), size, dt)
        assert all(math.isfinite(v) for v in stick)
        assert math.hypot(*stick) <= 1.0 + 1e-12


def test_spread_never_makes_a_participant_give_up_a_goal_within_a_second():
    from canalsa.users import Population

    wide = sample_participants(40, seed=0, population=Population("wide", spread=2.5))
    assert min(p.stall_time for p in wide) >= 1.0
    assert max(p.stall_time for p in wide) > PARAMETER_RANGES["stall_time"][1]  # still wider upwards


def test_on_the_way_back_the_participant_lines_up_with_the_next_cycles_object(straight_canal):
    # Carry on to the far end, come back, and grasp the next object: the participant lines the
    # tool up over it before the robot arrives at the start (where, in the laundry basket,
    # the tool comes down among the standing garments), so the last correction is short.
    from canalsa.users import Goal, Reach, TaskPlan

    beside = (0.45, 0.03, 0.30)
    start = (Press(("start", "reverse")),)
    there_and_back = (Press(("reverse",)), Travel("far"), Press(("reverse",)), Travel("start"))
    plan = TaskPlan("back", (start, there_and_back, (Reach((Goal("next", target=beside),)),)))
    participant = dataclasses.replace(sample_participant(0, 0), prepare_distance=0.05)
    controller = SharedController(straight_canal, mapping_from_name("view-aligned"), VIEW)
    user = SimulatedUser(participant, make_model("adaptive", participant),
                         Perception(straight_canal, VIEW, participant.reaction_time), plan)  # fmt: skip
    for _ in range(8_000):
        command = controller.tick(0.01, user.poll(controller.time))
        user.observe(command)
        if user.finished:
            break
    assert user.finished
    lining_up, final = user.reaches
    assert lining_up.goal == final.goal == "next"
    assert lining_up.how in ("reached", "arrived") and lining_up.end <= final.start
    assert final.how == "reached" and final.end - final.start < 1.0
    assert np.linalg.norm(np.asarray(command.position)[:2] - np.asarray(beside)[:2]) < participant.tolerance + 0.003
