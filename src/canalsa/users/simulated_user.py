"""A simulated participant as an input source: it watches the robot and works the stick and buttons.

:class:`SimulatedUser` has the interface of every input device (``poll(now) -> Intent``) plus
``observe(command)``, which the run loop calls after each controller tick: the participant sees
what the robot does. It carries out a :class:`~canalsa.users.goals.TaskPlan` step by step, then
presses stop (the end of the task time), with human limits:

* it reacts to what it saw one **reaction time** ago (:class:`~canalsa.users.perception.Perception`);
* it takes its **decision time** before each button press (shorter later in a session: practice);
* it updates its push every :data:`MOTOR_PERIOD` with a **noisy** push between the deadzone and
  its **maximum deflection** (:class:`~canalsa.users.motor.Hand`), proportional to the remaining
  error within its ``approach_radius``;
* it stops to look and plan for its ``think_time`` before each correction at an end of the
  canal (a grasp, a release, a stroke);
* it is satisfied within its **tolerance** of a goal, and accepts a position it cannot improve
  for ``stall_time`` of trying (the goal is out of reach): the pauses after noticing a wrong
  direction do not count, but neither do they restart the clock;
* it compares the motion it sees with the motion it wanted: when the robot keeps moving more
  than its ``notice_angle`` away (for :data:`NOTICE_TIME`), it **notices**, stops for its
  ``hesitation`` (half a decision time by default), **re-aims** with pushes no harder than its
  ``reaim_push`` until it has seen the robot go the right way for :data:`CONFIRM_TIME`, and tells its internal model
  (:class:`~canalsa.users.ExpectationModel` tries another stick hypothesis, :class:`~canalsa.users.AdaptiveModel` stops trusting its fit). Every
  push it sees the result of is also a learning sample for the model.

For the study's measures it exposes :attr:`SimulatedUser.wanted` (the world direction in which
it wants the tool to move now, from the true, undelayed scene), and counts of notices, presses and
failed grasps.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Generator
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..control import Command, ControllerState, Intent
from .goals import Goal, Grasp, Press, Reach, Release, Step, TaskPlan, Travel, Wait
from .motor import Hand
from .participant import Participant
from .perception import Percept, Perception

__all__ = ["MOTOR_PERIOD", "NOTICE_TIME", "CONFIRM_TIME", "StickModel", "ReachOutcome", "SimulatedUser"]

#: How often the participant changes their push, s.
MOTOR_PERIOD = 0.05

#: How long the robot must be seen going the wrong way before the participant notices, s.
NOTICE_TIME = 0.1

#: How long the robot must be seen going the right way before a hypothesis counts as working, s.
CONFIRM_TIME = 0.3

#: Slower perceived motion says nothing about its direction, m/s.
_MIN_SPEED = 0.002

#: Getting closer by less than this does not count as progress (for ``stall_time``), m.
_PROGRESS = 0.001

_MOVING = (ControllerState.RUNNING, ControllerState.CORRECTING, ControllerState.AT_END)

Behaviour = Generator[Intent, None, object]


class StickModel(Protocol):
    """What a participant believes the stick does, and how they revise it."""

    name: str

    def stick_direction(self, context: str, wanted: np.ndarray, normal: np.ndarray, now: float) -> np.ndarray:
        """Unit stick direction (2,) meant to move the tool along unit ``wanted`` (3,, view frame)."""
        ...

    def learn(self, context: str, stick: np.ndarray, velocity: np.ndarray) -> None:
        """One observed pair: stick held (2,) and tool velocity seen (3,, m/s, view frame)."""
        ...

    def noticed_wrong(self, context: str, now: float) -> None:
        """The participant noticed the robot going the wrong way."""
        ...

    def confirmed(self, context: str, now: float) -> None:
        """The robot went where the participant wanted for a while."""
        ...


@dataclass(frozen=True)
class ReachOutcome:
    """How one correction towards a goal ended.

    Attributes
    ----------
    goal : str
        The goal's name.
    start, end : float
        Controller times, s.
    distance : float
        Distance left to the goal (as the participant saw it, in the disk plane), m.
    how : str
        ``"reached"`` (within tolerance), ``"accepted"`` (no progress for ``stall_time``: out of
        reach) or ``"arrived"`` (lining up on the way ended when the robot reached the end).
    """

    goal: str
    start: float
    end: float
    distance: float
    how: str


@dataclass
class _Segment:
    """A push held between two motor updates, and what it was meant to do."""

    start: float
    end: float
    stick: np.ndarray
    wanted: np.ndarray
    epoch: int
    context: str


class SimulatedUser:
    """A simulated participant carrying out a task plan through the controller's intents.

    Parameters
    ----------
    participant : Participant
        Their limits and habits.
    model : StickModel
        Their internal model of the stick (expectation or adaptive).
    perception : Perception
        Their eyes on the canal, the robot and the task's objects.
    plan : TaskPlan
        What they want to do.
    progress : float
        Share of the session already done, in [0, 1] (practice shortens decisions).

    Attributes
    ----------
    finished : bool
        The plan is done.
    finish_time, start_time : float or None
        Controller time when the plan was done, and of the first button press, s.
    wanted : ndarray, shape (3,), or None
        Unit world direction in which the participant wants the tool to move now (the true
        in-plane error to the current goal); None when not correcting.
    notices, presses, failed_grasps : int
    reaches : list of ReachOutcome
        Every correction towards a goal, in order.
    """

    def __init__(
        self,
        participant: Participant,
        model: StickModel,
        perception: Perception,
        plan: TaskPlan,
        progress: float = 0.0,
    ):
        self.participant = participant
        self.model = model
        self.perception = perception
        self.plan = plan
        self.decision_time = participant.decision_time_at(progress)
        self.hand = Hand(participant, participant.rng(4))
        self.finished = False
        self.finish_time: float | None = None
        self.start_time: float | None = None
        self.wanted: np.ndarray | None = None
        self.notices = 0
        self.presses = 0
        self.failed_grasps = 0
        self.reaches: list[ReachOutcome] = []
        self._used: dict[str, set[str]] = {}
        self._prepared: tuple[Reach, Goal] | None = None
        self._segments: deque[_Segment] = deque()
        self._open: _Segment | None = None
        self._epoch = 0
        self._wrong_time = 0.0
        self._good_time = 0.0
        self._reaiming = False
        self._behaviour = self._run()

    # --- the input-source interface -----------------------------------------------------------
    def observe(self, command: Command) -> None:
        """See what the robot does after a controller tick."""
        self.perception.see(command)

    def poll(self, now: float) -> Intent:
        """The intent for the next tick (``now`` is unused: the participant keeps controller time)."""
        if self.finished:
            return Intent()
        try:
            return next(self._behaviour)
        except StopIteration:
            return Intent()

    @property
    def now(self) -> float:
        """The participant's clock: controller time of the last command seen, s."""
        return self.perception.now

    # --- the plan -----------------------------------------------------------------------------
    def _run(self) -> Behaviour:
        cycles = self.plan.cycles
        for number, cycle in enumerate(cycles):
            later = tuple(step for following in cycles[number + 1 :] for step in following)
            for index, step in enumerate(cycle):
                done = yield from self._do(step, cycle[index + 1 :] + later)
                if not done:
                    break
        yield from self._press(("stop",))  # the task is over: start -> stop is the task time
        self.finished = True
        self.finish_time = self.now

    def _do(self, step: Step, rest: tuple[Step, ...]) -> Behaviour:
        """Carry out one step (``rest``: the steps after it, in this cycle and the next ones);
        returns False when the rest of the cycle is given up."""
        if isinstance(step, Press):
            yield from self._press(step.actions)
        elif isinstance(step, Travel):
            yield from self._travel(step, rest)
        elif isinstance(step, Reach):
            goal = yield from self._reach(step)
            self._mark_used(step, goal)
        elif isinstance(step, Grasp):
            return (yield from self._grasp(step))
        elif isinstance(step, Release):
            goal = yield from self._reach(step.reach)
            yield from self._set_gripper(closed=False)
            self._mark_used(step.reach, goal)
        elif isinstance(step, Wait):
            yield from self._idle(step.seconds)
        return True

    def _idle(self, seconds: float) -> Behaviour:
        end = self.now + seconds
        while self.now < end - 1e-9:
            yield Intent()

    def _look(self) -> Behaviour:
        """Wait until there is something to react to; returns the delayed percept."""
        while (percept := self.perception.delayed()) is None:
            yield Intent()
        return percept

    def _press(self, actions: tuple[str, ...]) -> Behaviour:
        yield from self._idle(self.decision_time)
        self.presses += 1
        if self.start_time is None:
            self.start_time = self.now
        yield Intent.from_actions(pressed=actions)

    def _travel(self, step: Travel, rest: tuple[Step, ...]) -> Behaviour:
        """Let the robot run to an end; line up on the way with the next goal (on the way back,
        the next cycle's: the next object to grasp, before the tool comes down among the
        objects); reverse if it heads the wrong way."""
        heading = 1 if step.end == "far" else -1
        since = self.now
        upcoming = _next_reach(rest)
        prepared = not step.prepare or upcoming is None
        while True:
            percept = yield from self._look()
            if percept.time <= since:
                yield Intent()
                continue
            if self._arrived(percept, step.end):
                return
            wrong_end = percept.state is ControllerState.AT_END
            if wrong_end or (percept.state is ControllerState.RUNNING and percept.direction != heading):
                yield from self._press(("reverse",))
                since = self.now
                continue
            near = self.perception.remaining(percept) <= self.participant.prepare_distance
            if not prepared and near and percept.state is ControllerState.RUNNING:
                prepared = True
                goal = self._choose(upcoming, percept)
                self._prepared = (upcoming, goal)
                yield from self._correct(goal, prepare=True)
                continue
            yield Intent()

    def _arrived(self, percept: Percept, end: str) -> bool:
        if percept.state not in (ControllerState.AT_END, ControllerState.CORRECTING):
            return False
        return percept.s >= self.perception.canal.length - 1e-9 if end == "far" else percept.s <= 1e-9

    def _reach(self, reach: Reach, tolerance_scale: float = 1.0) -> Behaviour:
        """Stop to look and plan (``think_time``), choose the goal, correct towards it."""
        yield from self._idle(self.participant.think_time)
        percept = yield from self._look()
        goal = self._choose(reach, percept)
        yield from self._correct(goal, tolerance_scale)
        return goal

    def _grasp(self, step: Grasp) -> Behaviour:
        for attempt in range(step.attempts):
            yield from self._set_gripper(closed=False)
            goal = yield from self._reach(step.reach, tolerance_scale=0.6**attempt)
            yield from self._set_gripper(closed=True)
            held = self.perception.held_object()
            if held is not None and goal.target_object in (None, held):
                self._mark_used(step.reach, goal)
                return True
            self.failed_grasps += 1
        yield from self._set_gripper(closed=False)
        return False

    def _set_gripper(self, closed: bool) -> Behaviour:
        """Press the gripper button if the gripper is not as wanted, and watch it move."""
        percept = yield from self._look()
        if (percept.gripper >= 0.5) != closed:
            yield from self._press(("gripper_toggle",))
            yield from self._idle(self.participant.grasp_wait)

    def _choose(self, reach: Reach, percept: Percept) -> Goal:
        """The option the participant goes for: the one prepared for, else the nearest unused."""
        if self._prepared is not None and self._prepared[0] is reach:
            goal = self._prepared[1]
            self._prepared = None
            return goal
        used = self._used.get(reach.pool, set()) if reach.pool is not None else set()
        options = [g for g in reach.options if g.name not in used] or list(reach.options)
        return min(options, key=lambda g: float(np.linalg.norm(self._error(g, percept))))

    def _mark_used(self, reach: Reach, goal: Goal) -> None:
        if reach.pool is not None:
            self._used.setdefault(reach.pool, set()).add(goal.name)

    def _error(self, goal: Goal, percept: Percept) -> np.ndarray:
        """Target minus the point that should reach it, view frame (3,), metres."""
        held = self.perception.held_object()
        if goal.carried and held is not None:
            point = self.perception.object_position(held, percept)
        else:
            point = percept.position
        if goal.target is not None:
            target = self.perception.to_view(goal.target)
        else:
            target = self.perception.object_position(goal.target_object, percept)
        return target - point

    @staticmethod
    def _in_plane(vector: np.ndarray, percept: Percept) -> np.ndarray:
        return vector - (vector @ percept.normal) * percept.normal

    # --- the correction loop --------------------------------------------------------------------
    def _correct(self, goal: Goal, tolerance_scale: float = 1.0, prepare: bool = False) -> Behaviour:
        """Push until the goal is within tolerance, out of reach, or (preparing) the robot arrived."""
        p = self.participant
        tolerance = p.tolerance * tolerance_scale + goal.slack
        best, best_time = math.inf, self.now
        started = next_update = last_update = self.now
        stick = (0.0, 0.0)
        try:
            while True:
                percept = yield from self._look()
                now = self.now
                if now < next_update - 1e-9:
                    yield Intent(stick=stick)
                    continue
                self._update_wanted(goal)
                error = self._in_plane(self._error(goal, percept), percept)
                distance = float(np.linalg.norm(error))
                if distance <= tolerance:
                    return self._outcome(goal, started, distance, "reached")
                if prepare and percept.state not in (ControllerState.RUNNING, ControllerState.CORRECTING):
                    return self._outcome(goal, started, distance, "arrived")
                if distance < best - _PROGRESS:
                    best, best_time = distance, now
                elif now - best_time > p.stall_time:
                    return self._outcome(goal, started, distance, "accepted")
                if self._review(now):
                    self.notices += 1
                    self.model.noticed_wrong(percept.context, now)
                    self._close_segment(now)
                    self._epoch += 1
                    self._reaiming = True
                    stick = (0.0, 0.0)
                    paused = self.now
                    yield from self._idle(p.hesitation * self.decision_time)
                    best_time += self.now - paused  # the pause is not trying, nor does it start the clock again
                    next_update = last_update = self.now
                    continue
                direction = self.model.stick_direction(percept.context, error / distance, percept.normal, now)
                stick = self.hand.push(direction, self._push_size(distance), now - last_update)
                self._start_segment(now, stick, error / distance, percept.context)
                last_update, next_update = now, now + MOTOR_PERIOD
                yield Intent(stick=stick)
        finally:
            self._close_segment(self.now)
            self.wanted = None

    def _push_size(self, distance: float) -> float:
        """How hard to push (:meth:`Hand.push`'s size) with ``distance`` metres left: in
        proportion within ``approach_radius``, and no harder than ``reaim_push`` while re-aiming."""
        size = distance / self.participant.approach_radius
        return min(size, self.participant.reaim_push) if self._reaiming else size

    def _outcome(self, goal: Goal, started: float, distance: float, how: str) -> None:
        self.reaches.append(ReachOutcome(goal.name, started, self.now, distance, how))

    def _update_wanted(self, goal: Goal) -> None:
        """Where the participant really wants the tool to go now (for the wrong-direction measure)."""
        latest = self.perception.latest()
        error = self._in_plane(self._error(goal, latest), latest)
        norm = float(np.linalg.norm(error))
        self.wanted = self.perception.direction_to_world(error / norm) if norm > 0.0 else None

    def _start_segment(self, now: float, stick: tuple[float, float], wanted: np.ndarray, context: str) -> None:
        self._close_segment(now)
        self._open = _Segment(now, now, np.array(stick), wanted, self._epoch, context)

    def _close_segment(self, now: float) -> None:
        if self._open is not None:
            self._open.end = now
            if self._open.end > self._open.start and np.any(self._open.stick != 0.0):
                self._segments.append(self._open)
            self._open = None

    def _review(self, now: float) -> bool:
        """Look at the pushes whose effect is visible by now: learn, confirm, notice (returns True)."""
        visible = now - self.perception.reaction_time
        noticed = False
        while self._segments and self._segments[0].end <= visible + 1e-9:
            segment = self._segments.popleft()
            before, after = self.perception.at(segment.start), self.perception.at(segment.end)
            if before is None or after is None or after.time <= before.time:
                continue
            duration = after.time - before.time
            velocity = self._in_plane(after.position - before.position, after) / duration
            speed = float(np.linalg.norm(velocity))
            if speed < _MIN_SPEED:
                continue  # held against the canal's elastic limit, or not moving yet: no information
            self.model.learn(segment.context, segment.stick, velocity)
            if segment.epoch != self._epoch or noticed:
                continue
            cosine = float(velocity @ segment.wanted) / speed
            if cosine < math.cos(self.participant.notice_angle):
                self._wrong_time += duration
                self._good_time = 0.0
            else:
                self._good_time += duration
                self._wrong_time = 0.0
            if self._wrong_time >= NOTICE_TIME - 1e-9:
                noticed = True
                self._wrong_time = self._good_time = 0.0
            elif self._good_time >= CONFIRM_TIME - 1e-9:
                self.model.confirmed(segment.context, now)
                self._good_time = 0.0
                self._reaiming = False
        return noticed


def _next_reach(rest: tuple[Step, ...]) -> Reach | None:
    """The first reach in ``rest`` before the next travel (a reach after it is at another end)."""
    for step in rest:
        if isinstance(step, Travel):
            return None
        if (reach := _reach_of(step)) is not None:
            return reach
    return None


def _reach_of(step: Step) -> Reach | None:
    """The reach step inside a step, if it has one."""
    if isinstance(step, Reach):
        return step
    if isinstance(step, (Grasp, Release)):
        return step.reach
    return None
