"""The canal file: deterministic bytes, the typed configuration, and files of the older schema."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from canalsa import CanalConfig, build_canal, bundled_demonstrations, canal_from_directrix, smooth_canal
from canalsa.core.canal import CANAL_SCHEMA_VERSION, Canal
from canalsa.errors import CanalFileError

from conftest import arch_points

#: Written by the schema-1 code (canalsa 0.1.0 before the typed configuration) with
#: ``canalsa build .../relocation/demo1.csv .../relocation/demo2.csv --spacing 0.02``.
SCHEMA_1_FILE = Path(__file__).parent / "data" / "canal_schema1.npz"


def test_the_same_demonstrations_give_byte_identical_canal_files(tmp_path):
    demos = bundled_demonstrations("relocation")
    paths = []
    for name in ("first.npz", "second.npz"):
        canal = smooth_canal(build_canal(demos, CanalConfig(spacing=0.01))).canal
        paths.append(canal.save(tmp_path / name))
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_a_canal_file_holds_no_clock_readings():
    canal = smooth_canal(build_canal(bundled_demonstrations("painting"), CanalConfig(spacing=0.01))).canal
    assert "build_seconds" not in canal.provenance and "seconds" not in canal.provenance["smoothing"]


def test_the_typed_configuration_survives_a_round_trip(tmp_path):
    config = CanalConfig(spacing=0.01, radius_margin=0.1, axis_window=4)
    canal = build_canal(bundled_demonstrations("relocation"), config)
    loaded = Canal.load(canal.save(tmp_path / "canal.npz"))
    assert loaded.config == config and isinstance(loaded.config, CanalConfig)
    assert np.array_equal(loaded.x_axes, canal.x_axes)


def test_a_directrix_canal_keeps_its_axis_window_through_smoothing(tmp_path):
    canal = canal_from_directrix(arch_points(), 0.03, axis_window=3)
    assert canal.config.axis_window == 3
    smoothed = smooth_canal(canal).canal
    assert smoothed.config.axis_window == 3
    assert Canal.load(smoothed.save(tmp_path / "arch.npz")).config.axis_window == 3


def test_a_canal_needs_a_canal_config():
    canal = canal_from_directrix(arch_points(), 0.03)
    with pytest.raises(TypeError, match="config is a dict"):
        Canal(**{name: getattr(canal, name) for name in ("s", "centers", "tangents", "radii", "x_axes", "y_axes",
                                                         "handedness", "orientations", "orientation_spread")},
              config={"axis_window": 3})  # fmt: skip


def test_a_schema_1_file_still_loads():
    canal = Canal.load(SCHEMA_1_FILE)
    assert CANAL_SCHEMA_VERSION == 2
    assert canal.config == CanalConfig(spacing=0.02)
    assert canal.provenance["sources"][0].endswith("relocation/demo1.csv")
    assert canal.n_disks > 20 and canal.gripper is not None
    rebuilt = build_canal(bundled_demonstrations("relocation"), canal.config)
    assert rebuilt.n_disks == canal.n_disks


def test_a_stored_configuration_out_of_range_is_a_canal_file_error(tmp_path):
    import json

    with np.load(SCHEMA_1_FILE) as data:
        contents = {key: data[key] for key in data.files}
    meta = json.loads(str(contents["meta_json"]))
    meta["config"]["axis_window"] = 0
    contents["meta_json"] = np.array(json.dumps(meta))
    np.savez(tmp_path / "bad.npz", **contents)
    with pytest.raises(CanalFileError, match="bad.npz: .*axis_window = 0 is out of range"):
        Canal.load(tmp_path / "bad.npz")
