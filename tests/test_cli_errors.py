"""Error lines speak the user's words: the option as typed, no internal names, no numpy jargon."""

from __future__ import annotations

import os

import numpy as np
import pytest

from canalsa.cli import main
from canalsa.tasks import bundled_demonstration_paths

INTERNAL = ("mapping_from_name", "ViewFrame", "from_name", "Pass format=", "allow_pickle", "Traceback")


def _error(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert err, "no error printed"
    line = err[-1]
    assert line.startswith("error: ")
    assert not any(word in line for word in INTERNAL), line
    return line


@pytest.fixture
def canal_file(tmp_path):
    path = tmp_path / "canal.npz"
    assert main(["build", *map(str, bundled_demonstration_paths("relocation")), "-o", str(path)]) == 0
    return path


def test_an_undetectable_file_asks_for_the_format_option(tmp_path, capsys):
    odd = tmp_path / "demo.xyz"
    odd.write_bytes(b"\x00\x01 not a demonstration")
    assert main(["build", str(odd), str(odd), "-o", str(tmp_path / "c.npz")]) == 1
    assert "--format" in _error(capsys)


def test_an_unknown_mapping_names_the_option(capsys):
    assert main(["demo", "--mapping", "sideways", "--headless", "--duration", "1"]) == 1
    line = _error(capsys)
    assert line.startswith("error: --mapping: unknown input mapping 'sideways'")
    assert "dynamic" in line


def test_an_unknown_seat_names_the_option(capsys):
    assert main(["demo", "--user", "kitchen", "--headless", "--duration", "1"]) == 1
    assert _error(capsys).startswith("error: --user: unknown seat 'kitchen'")


@pytest.mark.parametrize("option", ["--task", "--scene"])
def test_run_with_an_unknown_scene_names_the_task_option(canal_file, tmp_path, option, capsys):
    assert main(["run", str(canal_file), option, "kitchen", "--headless", "--duration", "1", "-o", str(tmp_path)]) == 1
    line = _error(capsys)
    assert line.startswith("error: --task: unknown task 'kitchen'")
    assert "relocation, painting, laundry" in line
    assert not [p for p in tmp_path.iterdir() if p.is_dir()], "checked before a run folder is made"


def test_eval_names_the_option_of_a_bad_seat_or_task(capsys):
    assert main(["eval", "--user", "painting=kitchen"]) == 1
    assert _error(capsys).startswith("error: --user: unknown seat 'kitchen'")
    assert main(["eval", "--task", "cooking"]) == 1
    assert _error(capsys).startswith("error: --task: unknown task 'cooking'")


def test_keyboard_without_a_terminal_says_so_once():
    from canalsa.devices import TerminalKeyboard
    from canalsa.errors import ConfigError

    read, write = os.pipe()
    try:
        with pytest.raises(ConfigError) as caught:
            TerminalKeyboard(fd=read)
    finally:
        os.close(read)
        os.close(write)
    message = str(caught.value)
    assert message.startswith("keyboard input: standard input is not a terminal")
    assert message.count("keyboard input") == 1


def _object_array() -> np.ndarray:
    array = np.empty(2, dtype=object)
    array[0], array[1] = np.zeros((5, 3)), np.zeros((5, 3))
    return array


@pytest.mark.parametrize("keys", [("position", "orientation"), ("canalsa_format", "positions")])
def test_a_pickled_npz_is_named_as_such_not_in_numpys_words(tmp_path, keys, capsys):
    path = tmp_path / "demo.npz"
    arrays = {key: _object_array() for key in keys}
    if "canalsa_format" in arrays:
        arrays.update(canalsa_format=np.array("demonstration"), schema_version=np.array(1))
    np.savez(path, **arrays)
    assert main(["build", str(path), str(path), "-o", str(tmp_path / "c.npz")]) == 1
    assert "holds Python objects (pickled arrays)" in _error(capsys)
    assert main(["info", str(path)]) == 1
    _error(capsys)


def test_a_pickled_npy_is_named_as_such_with_a_forced_format(tmp_path, capsys):
    path = tmp_path / "demo.npy"
    np.save(path, _object_array())
    assert main(["build", str(path), str(path), "-o", str(tmp_path / "c.npz"), "--format", "npz"]) == 1
    assert "holds Python objects (pickled arrays)" in _error(capsys)
    assert main(["run", str(path), "--headless", "--duration", "1", "-o", str(tmp_path)]) == 1
    _error(capsys)


def test_library_errors_name_no_function():
    from canalsa.core.mapping import ViewFrame, mapping_from_name
    from canalsa.errors import ConfigError

    for call in (lambda: mapping_from_name("sideways"), lambda: ViewFrame.from_name("kitchen"),
                 lambda: ViewFrame.from_name("front", -1.0)):  # fmt: skip
        with pytest.raises(ConfigError) as caught:
            call()
        assert not any(word in str(caught.value) for word in INTERNAL), str(caught.value)


def test_eval_names_the_option_of_a_bad_number_or_user_model(capsys):
    assert main(["eval", "--participants", "0"]) == 2  # a usage error, before anything runs
    assert "'--participants'" in capsys.readouterr().err
    assert main(["eval", "--user-model", "psychic"]) == 1
    assert _error(capsys).startswith("error: --user-model: unknown user model 'psychic'")


def test_run_checks_the_robot_before_making_a_run_folder(canal_file, tmp_path, capsys):
    out = tmp_path / "runs"
    assert main(["run", str(canal_file), "--robot", "ur5", "--headless", "--duration", "1", "-o", str(out)]) == 1
    assert _error(capsys) == "error: --robot: unknown robot 'ur5'. Use one of sim, rosbridge, ros2"
    assert not out.exists()


def test_other_choices_are_listed_plainly_and_named_once(canal_file, tmp_path, capsys):
    assert main(["run", str(canal_file), "--input", "mind", "--headless", "-o", str(tmp_path)]) == 1
    line = _error(capsys)
    assert line.startswith("error: --input: unknown input 'mind'. Use one of auto, gamepad") and "[" not in line
    assert main(["demo", "--profile", "nope", "--headless", "--duration", "1", "-o", str(tmp_path)]) == 1
    line = _error(capsys)
    assert "no bundled gamepad profile named 'nope'" in line and "[" not in line
    assert main(["info", str(canal_file), "--robot", "ur5"]) == 1
    assert _error(capsys).count("--robot") == 2  # where, and the fix: "--robot: ... Use --robot sim"
    assert main(["build", str(canal_file), str(canal_file), "-o", str(tmp_path / "c.npz"), "--format", "zzz"]) == 1
    assert _error(capsys).startswith("error: --format: unknown format 'zzz'. Use one of geosacs-npz")
