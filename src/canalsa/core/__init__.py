"""The canal core: demonstrations in, a canal surface and its input mapping out.

Pure functions and frozen values on numpy arrays: no devices, robots, threads or clocks. Read it in
the order the data flows (see ``docs/architecture.md``):

* :mod:`~canalsa.core.geometry`: small vector and quaternion helpers.
* :mod:`~canalsa.core.demos`: :class:`~canalsa.core.demos.Demonstration` and its validation.
* :mod:`~canalsa.core.align`: DTW alignment of the demonstrations, step filter and splines,
  resampling by arc length.
* :mod:`~canalsa.core.radius`: the canal's radius from the aligned demonstrations.
* :mod:`~canalsa.core.frames`, :mod:`~canalsa.core.axes`: the disks' correction axes.
* :mod:`~canalsa.core.build`: :func:`~canalsa.core.build.build_canal`, the whole pipeline.
* :mod:`~canalsa.core.canal`: the :class:`~canalsa.core.canal.Canal` value and its queries;
  :mod:`~canalsa.core.disk`: one cross-section; :mod:`~canalsa.core.canal_file`: the ``.npz`` file.
* :mod:`~canalsa.core.smoothing`: end snapping and removal of crossing disks.
* :mod:`~canalsa.core.ratio`: the ratio rule (a point carried from one disk to another).
* :mod:`~canalsa.core.mapping`: the user's view frame and the joystick-to-disk mappings.

Nothing is imported here: ``import canalsa.core.canal`` loads only what the canal needs.
"""
