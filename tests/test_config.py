import pytest

from canalsa.control.controller_config import ControllerConfig
from canalsa.control.workspace import Workspace
from canalsa.core.canal_config import CanalConfig
from canalsa.core.mapping import DynamicMappingConfig, ViewFrame
from canalsa.core.placement import Placement
from canalsa.recording.teleop import TeleopConfig
from canalsa.typed_config import config_from_mapping, config_from_toml, config_to_dict
from canalsa.errors import ConfigError


def test_mapping_fills_a_config_with_type_checks():
    config = config_from_mapping(CanalConfig, {"spacing": 0.01, "dtw_band": 50, "radius_method": "plane"})
    assert config.spacing == 0.01 and config.dtw_band == 50 and config.radius_method == "plane"
    assert config_from_mapping(CanalConfig, {"dtw_band": None}).dtw_band is None


@pytest.mark.parametrize(
    "mapping, fragment",
    [
        ({"spacingg": 0.01}, "unknown setting(s) ['spacingg']"),
        ({"spacing": "fine"}, "setting 'spacing': expected a number"),
        ({"axis_window": 2.5}, "setting 'axis_window'"),
        ({"radius_method": "nearest"}, "not one of"),
        ({"spacing": 5.0}, "spacing = 5.0 is out of range"),
    ],
)
def test_bad_settings_name_the_setting(mapping, fragment):
    with pytest.raises(ConfigError) as info:
        config_from_mapping(CanalConfig, mapping, "canal.toml [canal]")
    assert fragment in str(info.value)


def test_toml_file_and_table(tmp_path):
    path = tmp_path / "canal.toml"
    path.write_text("[canal]\nspacing = 0.002\nradius_floor = 0.02\n")
    config = config_from_toml(CanalConfig, path, "canal")
    assert config.spacing == 0.002 and config.radius_floor == 0.02
    assert config_to_dict(config)["spacing"] == 0.002


def test_toml_syntax_error_names_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[canal\nspacing = 1\n")
    with pytest.raises(ConfigError, match="broken.toml:1: not valid TOML"):
        config_from_toml(CanalConfig, path)


def test_errors_in_a_toml_file_name_the_line(tmp_path):
    from canalsa.control.controller_config import ControllerConfig
    from canalsa.robots.rosbridge import load_rosbridge_config

    path = tmp_path / "canal.toml"
    path.write_text("# build settings\n[canal]\nspacing = 0.002\nradius_flor = 0.02\n")
    with pytest.raises(ConfigError, match=r"canal.toml:4 \[canal\]: unknown setting\(s\) \['radius_flor'\]"):
        config_from_toml(CanalConfig, path, "canal")
    path.write_text("[canal]\nspacing = 0.002\n\naxis_window = 0\n")
    with pytest.raises(ConfigError, match=r"canal.toml:4 \[canal\] \(CanalConfig\): axis_window = 0 is out of range"):
        config_from_toml(CanalConfig, path, "canal")
    path.write_text("[controller]\nmax_speed = 'fast'\n")
    with pytest.raises(ConfigError, match=r"canal.toml:2 \[controller\], setting 'max_speed'"):
        ControllerConfig.from_toml(path, "controller")
    robot = tmp_path / "robot.toml"
    robot.write_text("[rosbridge]\nurl = 'ws://a:9090'\ncommand_rate = 0\n")
    with pytest.raises(ConfigError, match=r"robot.toml:3 \[rosbridge\].*command_rate"):
        load_rosbridge_config(robot)


def test_a_missing_or_binary_toml_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError, match="no such configuration file"):
        config_from_toml(CanalConfig, tmp_path / "missing.toml")
    (tmp_path / "binary.toml").write_bytes(b"\xff\xfe[canal]")
    with pytest.raises(ConfigError, match="not UTF-8 text"):
        config_from_toml(CanalConfig, tmp_path / "binary.toml")


def test_number_checks_refuse_bools_huge_integers_and_non_finite_values():
    import numpy as np

    from canalsa.typed_config import is_integer, is_number, is_real

    assert is_number(1) and is_number(0.5) and is_number(np.float32(2.0)) and is_number(np.int64(3))
    for value in (True, np.bool_(True), 10**400, float("nan"), float("inf"), "1", None):
        assert not is_number(value), value
    assert is_real(float("inf")) and not is_real(True) and not is_real("1")
    assert is_integer(np.int64(3)) and not is_integer(True) and not is_integer(3.0)


@pytest.mark.parametrize(
    "make, fragment",
    [
        (lambda: ControllerConfig(max_speed=10**400), "max_speed = an integer of 401 digits is not finite"),
        (lambda: ControllerConfig(max_speed=float("nan")), "max_speed = nan is not a number"),
        (lambda: DynamicMappingConfig(angle_hysteresis=10**400), "angle_hysteresis = an integer of 401 digits"),
        (lambda: Workspace(reach=10**400), "reach = an integer of 401 digits"),
        (lambda: Placement(yaw=10**400), "not three finite metres and a finite yaw"),
        (lambda: TeleopConfig(speed=10**400), "speed = an integer of 401 digits"),
        (lambda: ControllerConfig(speed_levels=(0.01, 10**400)), "speed level an integer of 401 digits"),
        (lambda: ViewFrame.from_name("front", distance=10**400), "distance an integer of 401 digits"),
    ],
)
def test_settings_too_large_for_a_float_are_config_errors(make, fragment):
    with pytest.raises(ConfigError, match=fragment):
        make()
