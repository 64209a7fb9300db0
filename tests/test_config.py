import pytest

from canalsa.core.canal_config import CanalConfig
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
    with pytest.raises(ConfigError, match="broken.toml: not valid TOML"):
        config_from_toml(CanalConfig, path)
