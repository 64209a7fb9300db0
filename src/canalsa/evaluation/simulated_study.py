"""The simulated comparative study: design, episodes, and running them in parallel processes.

**Design.** Within subjects: every simulated participant does every task in every condition
(:mod:`canalsa.evaluation.conditions`: by default the paper's two, ``geosacs`` and ``ours``).
The order of the conditions is counterbalanced with a Williams design
(:func:`condition_orders`: a balanced Latin square, doubled for an odd number of conditions, so
that every condition comes first equally often and follows every other equally often);
participant ``k`` gets order ``k mod len(orders)``. Within a condition the tasks come in the order
given. Order matters because participants get quicker at deciding with practice
(:attr:`Participant.practice`). Each task has the paper's time limit (8 minutes), and the
participant sits where the paper's did (:data:`PAPER_SEATS`: in front of the robot for
relocation, behind it for painting, on its left for laundry) unless told otherwise.

**Pairing.** A participant meets the same start layout of a task (its seed is drawn from the
study seed, the participant and the task) and the same stream of motor noise in every
condition, so that differences between conditions come from the conditions.

**Episodes.** :func:`run_episode` builds everything an episode needs in its own process: the
task's canal as the condition builds it (from the bundled demonstrations), the task episode and
its own :class:`~canalsa.robots.sim.SimRobot`, the controller with the condition's mapping and
settings, and the simulated participant; then it runs headless (no rendering) until the participant's plan is done
or the time limit, and measures it (:mod:`canalsa.evaluation.measures`). :func:`run_study` runs
the episodes in a :class:`concurrent.futures.ProcessPoolExecutor` (``jobs`` processes, spawned)
or, with one job, in this process, or as Ray tasks on a cluster (:mod:`canalsa.evaluation.cluster`).
"""

from __future__ import annotations

import functools
import multiprocessing
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np

from ..core.canal import Canal
from ..core.mapping import VIEW_NAMES, ViewFrame, mapping_from_name
from ..errors import ConfigError
from ..tasks.scenes import TASKS, check_task
from ..users import MODEL_NAMES, Participant, Population, sample_participants
from .conditions import CONDITION_NAMES, PAPER_CONDITIONS, condition_named
from ..study.session_measures import summarize_session
from .measures import EpisodeMeasures
from ..vocabulary import PAPER_SEATS, PAPER_TIME_LIMIT, USER_MODELS

__all__ = [
    "USER_MODELS",
    "PAPER_TIME_LIMIT",
    "PAPER_SEATS",
    "StudyConfig",
    "EpisodeSpec",
    "EpisodeResult",
    "condition_orders",
    "study_design",
    "task_canal",
    "run_episode",
    "run_study",
]



@dataclass(frozen=True)
class StudyConfig:
    """What to simulate.

    Attributes
    ----------
    tasks : tuple of str
        Study tasks (:data:`canalsa.tasks.TASKS`).
    conditions : tuple of str
        Condition names (:data:`canalsa.evaluation.conditions.CONDITION_NAMES`), at least two.
    participants : int
        Number of simulated participants.
    seed : int
        Study seed: participants, layouts and noise follow from it.
    time_limit : float
        Limit per task, s.
    user_model : str
        "expectation", "adaptive" or "mixed" (:data:`USER_MODELS`).
    seats : dict of str to str, optional
        Where the participants sit per task (:data:`canalsa.core.mapping.VIEW_NAMES`); tasks not
        named sit as in the paper (:data:`PAPER_SEATS`).
    view : str, optional
        One seat for every task, overriding ``seats``.
    control_rate : float
        Controller and robot command rate, Hz.
    population : str or Population
        Preset of the participants' parameter ranges (a name from
        :data:`canalsa.users.POPULATIONS`, or a :class:`~canalsa.users.Population`).
    """

    tasks: tuple[str, ...] = TASKS
    conditions: tuple[str, ...] = PAPER_CONDITIONS
    participants: int = 20
    seed: int = 0
    time_limit: float = PAPER_TIME_LIMIT
    user_model: str = "adaptive"
    seats: dict[str, str] | None = None
    view: str | None = None
    control_rate: float = 100.0
    population: str | Population = "default"

    def __post_init__(self) -> None:
        where = "study configuration"
        object.__setattr__(self, "tasks", tuple(check_task(t) for t in self.tasks))
        object.__setattr__(self, "conditions", tuple(self.conditions))
        if not self.tasks:
            raise ConfigError("no task given", where, f"Use some of {list(TASKS)}")
        for name in self.conditions:
            if name not in CONDITION_NAMES:
                raise ConfigError(f"unknown condition {name!r}", where, f"Use some of {list(CONDITION_NAMES)}")
        if len(set(self.conditions)) < 2 or len(set(self.conditions)) != len(self.conditions):
            raise ConfigError(f"conditions {list(self.conditions)}", where, "Compare at least two different conditions")
        if len(set(self.tasks)) != len(self.tasks):
            raise ConfigError(f"tasks {list(self.tasks)} repeat a task", where, "Name each task once")
        if isinstance(self.participants, bool) or not isinstance(self.participants, int) or self.participants < 1:
            raise ConfigError(f"participants = {self.participants!r}", where, "Use a positive number, e.g. 20")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ConfigError(f"seed = {self.seed!r}", where, "Use a non-negative integer")
        if not 0.0 < self.time_limit < float("inf"):
            raise ConfigError(f"time_limit = {self.time_limit!r} s", where, "Use a positive number of seconds, e.g. 480")
        if self.user_model not in USER_MODELS:
            raise ConfigError(f"unknown user model {self.user_model!r}", where, f"Use one of {list(USER_MODELS)}")
        seats = dict(self.seats or {})
        for task, seat in seats.items():
            if task not in TASKS:
                raise ConfigError(f"seat given for unknown task {task!r}", where, f"Use some of {list(TASKS)}")
            if seat not in VIEW_NAMES:
                raise ConfigError(f"unknown seat {seat!r} for {task}", where, f"Use one of {list(VIEW_NAMES)}")
        if self.view is not None and self.view not in VIEW_NAMES:
            raise ConfigError(f"unknown view {self.view!r}", where, f"Use one of {list(VIEW_NAMES)}")
        object.__setattr__(self, "seats", {task: self.view or seats.get(task, PAPER_SEATS[task]) for task in self.tasks})
        from ..users import POPULATIONS, Population

        if not isinstance(self.population, Population) and self.population not in POPULATIONS:
            raise ConfigError(f"unknown population {self.population!r}", where, f"Use one of {list(POPULATIONS)}")
        if not 1.0 <= self.control_rate <= 2000.0:
            raise ConfigError(f"control_rate = {self.control_rate!r} Hz", where, "Use 1 to 2000 Hz, e.g. 100")

    def seat_of(self, task: str) -> str:
        """Where the participants sit for ``task``."""
        return self.seats[task]

    def model_of(self, participant: Participant) -> str:
        """The internal model participant ``participant`` uses."""
        if self.user_model == "mixed":
            return MODEL_NAMES[participant.number % 2]
        return self.user_model


@dataclass(frozen=True)
class EpisodeSpec:
    """One participant doing one task in one condition.

    Attributes
    ----------
    participant : Participant
    task : str
    condition : str
        The condition's name (:data:`canalsa.evaluation.conditions.CONDITIONS`).
    order : int
        Position of the episode in the participant's session, 0-based.
    session_length : int
        Episodes in the participant's session.
    user_model : str
        "expectation" or "adaptive".
    layout_seed : int
        Seed of the task's start layout (the same in every condition).
    time_limit : float
        s.
    view : str
        Where the participant sits.
    control_rate : float
        Hz.
    """

    participant: Participant
    task: str
    condition: str
    order: int
    session_length: int
    user_model: str
    layout_seed: int
    time_limit: float
    view: str
    control_rate: float

    @property
    def progress(self) -> float:
        """Share of the session done before this episode, in [0, 1]."""
        return self.order / max(1, self.session_length - 1)

    @property
    def participant_id(self) -> str:
        """``"P01"``, ``"P02"``, ...: the participant's label in the results."""
        return f"P{self.participant.number + 1:02d}"


@dataclass(frozen=True)
class EpisodeResult:
    """What one episode gave.

    Attributes
    ----------
    spec : EpisodeSpec
    measures : EpisodeMeasures
    simulated_seconds : float
        Controller time of the run, s.
    run_seconds : float
        Wall-clock time of the run loop, s.
    wall_seconds : float
        Wall-clock time of the whole episode (building the robot and the canal included), s.
    reach_outcomes : dict of str to int
        How the participant's corrections ended: ``"reached"``, ``"accepted"``, ``"arrived"``.
    """

    spec: EpisodeSpec
    measures: EpisodeMeasures
    simulated_seconds: float
    run_seconds: float
    wall_seconds: float
    reach_outcomes: dict[str, int]

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second of the run loop."""
        return self.simulated_seconds / max(self.run_seconds, 1e-9)


def condition_orders(conditions: Sequence[str]) -> list[tuple[str, ...]]:
    """A Williams design: orders of the conditions balanced for position and carry-over.

    The first order is ``0, 1, n-1, 2, n-2, ...``; the others add 1, 2, ... modulo ``n``. For
    an odd ``n`` the reversed orders are added, which balances first-order carry-over.

    Parameters
    ----------
    conditions : sequence of str

    Returns
    -------
    list of tuple of str
        ``n`` orders for even ``n``, ``2 n`` for odd ``n``.
    """
    n = len(conditions)
    first, low, high = [0], 1, n - 1
    while len(first) < n:
        first.append(low)
        low += 1
        if len(first) < n:
            first.append(high)
            high -= 1
    rows = [[(k + shift) % n for k in first] for shift in range(n)]
    if n % 2:
        rows += [row[::-1] for row in rows]
    return [tuple(conditions[k] for k in row) for row in rows]


def study_design(config: StudyConfig) -> list[EpisodeSpec]:
    """Every episode of the study, participant by participant, in session order."""
    orders = condition_orders(config.conditions)
    specs = []
    length = len(config.conditions) * len(config.tasks)
    for participant in sample_participants(config.participants, config.seed, config.population):
        order = orders[participant.number % len(orders)]
        position = 0
        for condition in order:
            for task in config.tasks:
                layout = np.random.default_rng([config.seed, participant.number, TASKS.index(task), 7])
                specs.append(
                    EpisodeSpec(
                        participant=participant,
                        task=task,
                        condition=condition,
                        order=position,
                        session_length=length,
                        user_model=config.model_of(participant),
                        layout_seed=int(layout.integers(2**31)),
                        time_limit=config.time_limit,
                        view=config.seat_of(task),
                        control_rate=config.control_rate,
                    )
                )
                position += 1
    return specs


@functools.lru_cache(maxsize=None)
def task_canal(task: str) -> Canal:
    """The canal of a study task, built from its bundled demonstrations (once per process)."""
    from ..core.build import build_canal
    from ..tasks import bundled_demonstrations

    return build_canal(bundled_demonstrations(task))


class _EpisodeScene:
    """The task episode's objects as the participant sees them (a :class:`~canalsa.users.SceneView`)."""

    def __init__(self, episode) -> None:
        self._episode = episode
        self._names = [movable.name for movable in episode.rules.movables]

    def object_positions(self) -> np.ndarray:
        return self._episode.body_poses()[0]

    def held_object(self) -> int | None:
        name = self._episode.held
        return None if name is None else self._names.index(name)


def run_episode(spec: EpisodeSpec, canal: Canal | None = None, session_log: str | None = None) -> EpisodeResult:
    """Run one episode headless and measure it (see the module docstring).

    Every object is built here, so episodes can run in separate processes.

    Parameters
    ----------
    spec : EpisodeSpec
    canal : Canal, optional
        Run this canal instead of the condition's (e.g. a refined one, ``benchmarks/refine_study.py``).
        The task stays the condition's: the participant's plan (on the painting task, where the
        drawing goes: at the end of the task's canal) is made from the condition's canal.
    session_log : str, optional
        Write the episode's session log (JSON Lines) to this path.
    """
    from ..robots.sim import SimRobot  # first: chooses the OpenGL backend before mujoco loads
    from ..robots import GuardedRobot
    from ..control import SharedController
    from ..runner import RunConfig, Runner
    from ..sim_tasks.episode import make_episode
    from ..users import Perception, SimulatedUser, make_model, task_plan
    from ..users.goals import intended_labels
    from .measures import WrongDirectionMeter, dice_similarity, episode_measures

    started = time.perf_counter()
    condition = condition_named(spec.condition)
    task_canal_ = condition.canal(spec.task)
    canal = task_canal_ if canal is None else canal
    episode = make_episode(spec.task, seed=spec.layout_seed)
    robot = GuardedRobot(SimRobot(scene=episode.add_to_spec))
    try:
        episode.attach(robot)
        view = ViewFrame.from_name(spec.view)
        mapping = mapping_from_name(condition.mapping)
        controller = SharedController(canal, mapping, view, config=condition.controller_config())
        participant = spec.participant
        plan = task_plan(spec.task, task_canal_, episode.body_poses()[0], participant)
        perception = Perception(canal, view, participant.reaction_time, _EpisodeScene(episode))
        model = make_model(spec.user_model, participant)
        user = SimulatedUser(participant, model, perception, plan, progress=spec.progress)
        config = RunConfig(control_rate=spec.control_rate, realtime=False)
        meter = WrongDirectionMeter(user, 1.0 / config.control_rate)
        runner = Runner(controller, robot, meter, episode=episode, config=config)
        runner.robot_state = episode.approach_start(canal)
        result = runner.run(duration=spec.time_limit, until=lambda: user.finished)
        score = episode.score()
        success = dice_similarity(episode.canvas.labels, intended_labels(plan.drawing)) if plan.drawing else score.value
    finally:
        robot.close()
    if session_log is not None:
        controller.log.write_jsonl(session_log)
    measures = episode_measures(summarize_session(controller.log, spec.time_limit), user, meter, success, score.value, spec.time_limit)
    outcomes = {how: sum(r.how == how for r in user.reaches) for how in ("reached", "accepted", "arrived")}
    return EpisodeResult(
        spec=spec,
        measures=measures,
        simulated_seconds=result.simulated_seconds,
        run_seconds=result.wall_seconds,
        wall_seconds=time.perf_counter() - started,
        reach_outcomes=outcomes,
    )


def run_study(
    specs: Sequence[EpisodeSpec],
    jobs: int = 1,
    on_result: Callable[[EpisodeResult], None] | None = None,
    cluster: str | None = None,
) -> list[EpisodeResult]:
    """Run episodes, in ``jobs`` spawned processes (in this process for one job), or on Ray.

    Parameters
    ----------
    specs : sequence of EpisodeSpec
    jobs : int
        Number of worker processes, >= 1 (with ``cluster="local"``: the local Ray's CPUs).
    on_result : callable, optional
        Called in this process with each result as it arrives (e.g. to advance a progress bar).
    cluster : str, optional
        Run the episodes as Ray tasks (:mod:`canalsa.evaluation.cluster`): ``"local"`` starts
        a Ray on this machine, anything else is the address of a running cluster
        (``"ray://head:10001"``, ``"auto"``).

    Returns
    -------
    list of EpisodeResult
        In the order of ``specs`` (the results depend on neither ``jobs`` nor ``cluster``:
        every episode is determined by its spec).

    Raises
    ------
    ConfigError
        If ``jobs`` is not a positive integer, or Ray is missing or cannot connect.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigError(f"jobs = {jobs!r}", "run_study", "Use a positive number of processes, e.g. 2")
    notify = on_result or (lambda result: None)
    if cluster is not None:
        from .cluster import run_on_ray

        return run_on_ray(specs, cluster, jobs, notify)
    if jobs == 1:
        results = []
        for spec in specs:
            results.append(run_episode(spec))
            notify(results[-1])
        return results
    slots: list[EpisodeResult | None] = [None] * len(specs)
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=context)
    try:
        futures = {pool.submit(run_episode, spec): index for index, spec in enumerate(specs)}
        for future in as_completed(futures):
            slots[futures[future]] = result = future.result()
            notify(result)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return [result for result in slots if result is not None]
