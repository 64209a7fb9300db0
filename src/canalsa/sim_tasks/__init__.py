"""The study tasks in the MuJoCo simulator: task scenes and seeded episodes with scores.

* :mod:`~canalsa.sim_tasks.mujoco_scenes`: adds a task's furniture, fixtures and objects to a robot's scene.
* :mod:`~canalsa.sim_tasks.episode`: :class:`~canalsa.sim_tasks.episode.TaskEpisode`, one seeded run
  with the simplified grasp and the task's score.

The tasks' pure geometry and rules stay in :mod:`canalsa.tasks`; this package needs the ``sim``
extra (MuJoCo). See ``docs/tasks_sim.md``.
"""
