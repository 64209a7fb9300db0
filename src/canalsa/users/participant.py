"""Simulated participants: the human limits of one person, sampled reproducibly from a seed.

A :class:`Participant` is a frozen value: how late they react, how long they take to decide on a
button, the deadzone of their stick, how far they can push it, how noisy their pushes are, how
precise they want to be, how they notice that the robot goes the wrong way, and how long they
remember what worked. :func:`sample_participants` draws them: participant ``k`` of seed ``s`` is
always the same person, whatever the number of participants drawn (its generator is
``numpy.random.default_rng([s, k])``).

A :class:`Population` scales the ranges the parameters are drawn from with seven knobs (how slow,
how noisy, how much trial and error, how fast they learn, how long they stop to think before a
step, how different the people are from each other, how carefully they approach a goal); :data:`POPULATIONS` holds the named
presets, among them the one calibrated on the paper's GeoSACS column (``docs/evaluation.md``).
The same seed gives the same people in every population: only the ranges stretch.

The ranges are those of a healthy adult using a gamepad thumbstick (visual-motor reaction about
0.25 s, choice decisions under a second or two); ``docs/evaluation.md`` lists them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields

import numpy as np

from ..errors import ConfigError

__all__ = [
    "Participant",
    "PARAMETER_RANGES",
    "Population",
    "KNOB_NAMES",
    "POPULATIONS",
    "sample_participant",
    "sample_participants",
]

#: Range ``(low, high)`` of the uniform distribution each sampled parameter is drawn from.
PARAMETER_RANGES: dict[str, tuple[float, float]] = {
    "reaction_time": (0.18, 0.35),
    "decision_time": (0.5, 1.5),
    "deadzone": (0.08, 0.22),
    "max_deflection": (0.65, 1.0),
    "direction_noise": (math.radians(3.0), math.radians(12.0)),
    "magnitude_noise": (0.04, 0.15),
    "noise_time": (0.3, 0.8),
    "tolerance": (0.003, 0.006),
    "approach_radius": (0.010, 0.020),
    "notice_angle": (math.radians(55.0), math.radians(75.0)),
    "stall_time": (1.5, 3.0),
    "grasp_wait": (0.6, 1.0),
    "prepare_distance": (0.03, 0.07),
    "memory_time": (20.0, 90.0),
    "forgetting": (0.90, 0.97),
    "practice": (0.1, 0.3),
    "think_time": (0.5, 2.0),
}

#: Parameters added to the model later: drawn after ``guess_sign``, so that the earlier draws,
#: and with them every participant of a seed, stay as they were.
_DRAWN_LAST = ("think_time",)

#: Values a stretched range (:attr:`Population.spread`) may not pass: ``name -> (low, high)``.
_HARD_LIMITS: dict[str, tuple[float, float]] = {
    "deadzone": (0.0, 0.3),
    "max_deflection": (0.4, 1.0),
    "forgetting": (0.5, 0.995),
    "practice": (0.0, 0.6),
    "notice_angle": (math.radians(20.0), math.radians(120.0)),
    "stall_time": (1.0, math.inf),
    "prepare_distance": (0.02, math.inf),
}


@dataclass(frozen=True)
class Participant:
    """The human limits and habits of one simulated participant.

    Attributes
    ----------
    number : int
        Index of the participant in the study (0-based).
    seed : int
        Seed of the participant's own random stream (noise, trial order).
    reaction_time : float
        Delay between what happens and what the participant reacts to, s.
    decision_time : float
        Time to decide on and press a button (start, gripper, reverse), s.
    deadzone : float
        Radial deadzone of the participant's stick, fraction of full deflection: smaller pushes
        give nothing, larger ones are rescaled (:func:`canalsa.devices.profile.shape_stick`).
    max_deflection : float
        Largest deflection the participant's thumb gives, in (0, 1].
    direction_noise : float
        Standard deviation of the direction of a push, rad.
    magnitude_noise : float
        Relative standard deviation of the size of a push.
    noise_time : float
        Correlation time of the push noise (an Ornstein-Uhlenbeck process), s.
    tolerance : float
        Distance from a goal at which the participant is satisfied, m.
    approach_radius : float
        Distance from a goal below which pushes get gentler (proportional), m.
    notice_angle : float
        The participant notices a wrong direction when the robot moves more than this angle
        away from where they wanted, rad.
    stall_time : float
        Time without getting closer after which the participant accepts the position (the
        goal is out of reach), s.
    grasp_wait : float
        Time the participant watches the fingers close or open, s.
    prepare_distance : float
        Distance before the end of the canal at which the participant starts lining the tool
        up with the next goal, m.
    memory_time : float
        How long the expectation user remembers a stick direction that worked, s.
    forgetting : float
        Forgetting factor of the adaptive user's recursive least squares, per sample, in (0, 1].
    practice : float
        Fraction by which decisions get faster from the first to the last episode of a session.
    guess_sign : float
        +1 or -1: the participant's guess for a stick axis their expectation does not cover.
    hesitation : float
        Pause after noticing a wrong direction, as a fraction of the decision time.
    think_time : float
        Pause before each correction at an end of the canal (grasp, release, stroke): the
        participant looks at the scene and plans what to do next, s.
    reaim_push : float
        After noticing a wrong direction, the participant re-aims with pushes no harder than
        this (the push size of :meth:`canalsa.users.motor.Hand.push`, in (0, 1]) until they see
        the robot go the right way for a while; 1 (default): no gentler than usual.
    """

    number: int
    seed: int
    reaction_time: float = 0.25
    decision_time: float = 0.9
    deadzone: float = 0.15
    max_deflection: float = 0.9
    direction_noise: float = math.radians(6.0)
    magnitude_noise: float = 0.08
    noise_time: float = 0.5
    tolerance: float = 0.004
    approach_radius: float = 0.015
    notice_angle: float = math.radians(65.0)
    stall_time: float = 2.0
    grasp_wait: float = 0.8
    prepare_distance: float = 0.05
    memory_time: float = 60.0
    forgetting: float = 0.94
    practice: float = 0.2
    guess_sign: float = 1.0
    hesitation: float = 0.5
    think_time: float = 1.0
    reaim_push: float = 1.0

    def __post_init__(self) -> None:
        where = f"Participant {self.number}"
        for spec in fields(self):
            value = getattr(self, spec.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ConfigError(f"{spec.name} = {value!r} is not a finite number", where)
        positive = ("reaction_time", "decision_time", "noise_time", "tolerance", "approach_radius",
                    "stall_time", "grasp_wait", "prepare_distance", "memory_time")  # fmt: skip
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ConfigError(f"{name} = {getattr(self, name)!r} must be positive", where)
        checks = [
            (0.0 <= self.deadzone < 1.0, "deadzone", "in [0, 1)"),
            (self.deadzone < self.max_deflection <= 1.0, "max_deflection", "in (deadzone, 1]"),
            (self.direction_noise >= 0.0, "direction_noise", ">= 0"),
            (self.magnitude_noise >= 0.0, "magnitude_noise", ">= 0"),
            (0.0 < self.notice_angle < math.pi, "notice_angle", "in (0, pi)"),
            (0.0 < self.forgetting <= 1.0, "forgetting", "in (0, 1]"),
            (0.0 <= self.practice < 1.0, "practice", "in [0, 1)"),
            (self.guess_sign in (1.0, -1.0), "guess_sign", "+1 or -1"),
            (self.hesitation >= 0.0, "hesitation", ">= 0"),
            (self.think_time >= 0.0, "think_time", ">= 0"),
            (0.0 < self.reaim_push <= 1.0, "reaim_push", "in (0, 1]"),
        ]
        for ok, name, allowed in checks:
            if not ok:
                raise ConfigError(f"{name} = {getattr(self, name)!r} is out of range", where, f"Use a value {allowed}")

    def decision_time_at(self, progress: float) -> float:
        """Decision time after a share ``progress`` in [0, 1] of the session: practice speeds it up, s."""
        return self.decision_time * (1.0 - self.practice * min(max(progress, 0.0), 1.0))

    def rng(self, *stream: int) -> np.random.Generator:
        """A generator of this participant's own random stream (extra integers select sub-streams)."""
        return np.random.default_rng([self.seed, self.number, *stream])


@dataclass(frozen=True)
class Population:
    """How the participants' parameter ranges are stretched: seven knobs, 1 = the default ranges.

    Attributes
    ----------
    name : str
    reaction : float
        Multiplies the ranges of ``reaction_time``, ``decision_time`` and ``grasp_wait``: how
        slow the participants are to see, decide and press.
    noise : float
        Multiplies the ranges of ``direction_noise`` and ``magnitude_noise`` (the latter
        capped at 0.5).
    trial_and_error : float
        Multiplies ``stall_time`` (how long they keep trying for a goal) and ``hesitation``
        (how long they pause after noticing a wrong direction, default 0.5 decision times).
    learning : float
        Learning rate: multiplies ``1 - forgetting`` (the adaptive user's forgetting,
        capped at 0.5) and ``practice`` (capped at 0.6), and divides ``memory_time``.
    pause : float
        Multiplies ``think_time``, the pause to look and plan before each correction at an end.
    spread : float
        How different the participants are: every sampled parameter's distance from the middle
        of its range (:data:`PARAMETER_RANGES`) is multiplied by it before the other knobs act
        (kept positive and within the parameter's hard limits), in [0.1, 2.5]. 1 keeps the ranges;
        2 doubles their widths around the same middles.
    care : float
        How carefully the participants approach a goal: multiplies ``approach_radius`` (the
        distance below which their pushes get gentler, so a larger one is a longer, slower final
        approach of small nudges) and sets ``reaim_push`` to ``min(1, 1 / care)`` (after the robot
        went the wrong way, they re-aim with gentler pushes until the new direction works).
    description : str
    """

    name: str
    reaction: float = 1.0
    noise: float = 1.0
    trial_and_error: float = 1.0
    learning: float = 1.0
    pause: float = 1.0
    spread: float = 1.0
    care: float = 1.0
    description: str = ""

    def __post_init__(self) -> None:
        for knob in KNOB_NAMES:
            value = getattr(self, knob)
            low, high = (0.1, 2.5) if knob == "spread" else (0.05, 20.0)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
                raise ConfigError(f"{knob} = {value!r}", f"population {self.name!r}", f"Use a scale in [{low}, {high}]")
            object.__setattr__(self, knob, float(value))

    def knobs(self) -> dict[str, float]:
        """The seven knobs by name (:data:`KNOB_NAMES`)."""
        return {k: getattr(self, k) for k in KNOB_NAMES}

    def apply(self, participant: Participant) -> Participant:
        """The participant as this population stretches them (same draws, scaled values)."""
        p = _spread(participant, self.spread)
        return dataclasses.replace(
            p,
            reaction_time=p.reaction_time * self.reaction,
            decision_time=p.decision_time * self.reaction,
            grasp_wait=p.grasp_wait * self.reaction,
            direction_noise=p.direction_noise * self.noise,
            magnitude_noise=min(p.magnitude_noise * self.noise, 0.5),
            stall_time=p.stall_time * self.trial_and_error,
            hesitation=p.hesitation * self.trial_and_error,
            forgetting=1.0 - min((1.0 - p.forgetting) * self.learning, 0.5),
            practice=min(p.practice * self.learning, 0.6),
            memory_time=p.memory_time / self.learning,
            think_time=p.think_time * self.pause,
            approach_radius=p.approach_radius * self.care,
            reaim_push=min(1.0, 1.0 / self.care),
        )


#: The knobs of a :class:`Population`, in order.
KNOB_NAMES = ("reaction", "noise", "trial_and_error", "learning", "pause", "spread", "care")


def _spread(participant: Participant, factor: float) -> Participant:
    """Every sampled parameter moved ``factor`` times as far from the middle of its range."""
    if factor == 1.0:
        return participant
    values = {}
    for name, (low, high) in PARAMETER_RANGES.items():
        middle = 0.5 * (low + high)
        floor, ceiling = _HARD_LIMITS.get(name, (0.1 * low, math.inf))
        values[name] = float(np.clip(middle + factor * (getattr(participant, name) - middle), floor, ceiling))
    values["max_deflection"] = max(values["max_deflection"], values["deadzone"] + 0.2)
    return dataclasses.replace(participant, **values)


#: Named populations. ``"paper-geosacs-fit"`` is fitted so that the ``geosacs`` condition of
#: ``canalsa eval`` reproduces the paper's GeoSACS column (``docs/evaluation.md``,
#: :mod:`canalsa.evaluation.calibration`).
POPULATIONS: dict[str, Population] = {
    p.name: p
    for p in (
        Population("default", description="healthy adults with a gamepad thumbstick (the ranges above)"),
        Population(
            "paper-geosacs-fit", reaction=1.47, noise=3.0, trial_and_error=3.97, learning=0.25, pause=6.97,
            spread=2.5, care=6.0,
            description="fitted by canalsa calibrate on the paper's GeoSACS column (surrogate search, 14 evaluations, "
            "4 participants, relocation and laundry; docs/evaluation.md)",
        ),  # fmt: skip
    )
}


def sample_participant(number: int, seed: int = 0) -> Participant:
    """Draw participant ``number`` of study seed ``seed``.

    Every parameter of :data:`PARAMETER_RANGES` is uniform in its range and ``guess_sign`` is
    +1 or -1 with equal chances, from ``numpy.random.default_rng([seed, number])``.

    Parameters
    ----------
    number : int
        Index of the participant, >= 0.
    seed : int
        Seed of the study, >= 0.

    Raises
    ------
    ConfigError
        If ``number`` or ``seed`` is not a non-negative integer.
    """
    for name, value in (("number", number), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ConfigError(f"{name} = {value!r} is not a non-negative integer", "sample_participant")
    rng = np.random.default_rng([int(seed), int(number)])
    first = {name: bounds for name, bounds in PARAMETER_RANGES.items() if name not in _DRAWN_LAST}
    values = {name: float(rng.uniform(low, high)) for name, (low, high) in first.items()}
    values["guess_sign"] = 1.0 if rng.random() < 0.5 else -1.0
    values.update({name: float(rng.uniform(*PARAMETER_RANGES[name])) for name in _DRAWN_LAST})
    return Participant(number=int(number), seed=int(seed), **values)


def sample_participants(count: int, seed: int = 0, population: str | Population = "default") -> tuple[Participant, ...]:
    """Draw participants ``0 .. count - 1`` of study seed ``seed`` (see :func:`sample_participant`).

    Parameters
    ----------
    count, seed : int
    population : str or Population
        A name from :data:`POPULATIONS` or a :class:`Population`: scales the drawn values.

    Raises
    ------
    ConfigError
        If ``count`` is not a positive integer or the population is unknown.
    """
    if isinstance(population, str):
        if population not in POPULATIONS:
            raise ConfigError(f"unknown population {population!r}", "sample_participants", f"Use one of {list(POPULATIONS)}")
        population = POPULATIONS[population]
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ConfigError(f"count = {count!r} is not a positive integer", "sample_participants", "Use e.g. 20")
    return tuple(population.apply(sample_participant(k, seed)) for k in range(int(count)))
