"""Running the study's episodes on a Ray cluster (the optional ``cluster`` extra).

``canalsa eval --cluster ADDRESS`` sends every episode to Ray as one task
(:func:`run_on_ray`); ``--cluster local`` starts a Ray on this machine with ``--jobs`` CPUs.
Each task runs :func:`~canalsa.evaluation.simulated_study.run_episode` on its
:class:`~canalsa.evaluation.simulated_study.EpisodeSpec`, and an episode is determined by its spec (the
participant, the layout seed, the noise streams), so the results are those of the process pool
for the same study seed, in the order of the specs. The workers need canalsa with the ``sim``
extra installed (on a remote cluster: the same version as the driver); the driver's
``MUJOCO_GL`` is passed on to them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence

from ..errors import ConfigError, MissingDependencyError

__all__ = ["LOCAL", "run_on_ray"]

#: The ``--cluster`` value that starts a Ray on this machine.
LOCAL = "local"


def _ray():
    try:
        import ray
    except ImportError:
        raise MissingDependencyError(
            "Ray is not installed", "canalsa eval --cluster", "Install the extra: pip install 'canalsa[cluster]'"
        ) from None
    return ray


def _connect(ray, address: str, jobs: int) -> bool:
    """Connect to (or start) Ray; returns True when this call started it (and must shut it down)."""
    if ray.is_initialized():
        return False
    environment = {"env_vars": {"MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}}
    options = dict(runtime_env=environment, include_dashboard=False, log_to_driver=False, logging_level="warning")
    try:
        if address == LOCAL:
            ray.init(num_cpus=jobs, **options)
        else:
            ray.init(address=address, **options)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise ConfigError(f"cannot connect to the Ray cluster {address!r} ({exc})", "canalsa eval --cluster",
                          "Start it (ray start --head) or pass 'local'") from None  # fmt: skip
    return True


def run_on_ray(specs: Sequence, address: str, jobs: int, notify: Callable) -> list:
    """Run the episodes of ``specs`` as Ray tasks; results in the order of ``specs``.

    Parameters
    ----------
    specs : sequence of EpisodeSpec
    address : str
        ``"local"`` or a Ray address.
    jobs : int
        CPUs of a local Ray.
    notify : callable
        Called with each result as it arrives.
    """
    from .simulated_study import run_episode

    ray = _ray()
    started = _connect(ray, address, jobs)
    try:
        task = ray.remote(num_cpus=1)(run_episode)
        pending = {task.remote(spec): index for index, spec in enumerate(specs)}
        slots = [None] * len(specs)
        waiting = list(pending)
        while waiting:
            done, waiting = ray.wait(waiting, num_returns=1)
            for reference in done:
                slots[pending[reference]] = result = ray.get(reference)
                notify(result)
        return slots
    finally:
        if started:
            ray.shutdown()
