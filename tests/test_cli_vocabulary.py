"""The command line speaks one vocabulary (docs/cli.md): walk every subcommand's options."""

from __future__ import annotations

import re

import pytest
import typer.main

from canalsa.cli import app, main
from canalsa.cli_vocabulary import DEPRECATED, names_of, renamed_options


def _commands(command=None, path=()):
    """(path, click command) of every leaf subcommand."""
    command = command or typer.main.get_command(app)
    import click

    ctx = click.Context(command)
    if hasattr(command, "list_commands"):
        for name in command.list_commands(ctx):
            yield from _commands(command.get_command(ctx, name), (*path, name))
    else:
        yield " ".join(path), command


COMMANDS = dict(_commands())


def _options(command) -> dict[str, object]:
    """Every spelling (long and short) -> its option, help excluded."""
    return {opt: p for p in command.params if p.param_type_name == "option" for opt in (*p.opts, *p.secondary_opts)}


#: One name per idea: spellings that must not appear as options (the idea's name in brackets).
SYNONYMS = {
    "--view": "--user", "--seat": "--user", "--seats": "--user",
    "--scene": "--task", "--tasks": "--task",
    "--mappings": "--mapping", "--conditions": "--condition", "--measures": "--measure",
    "--out": "--output", "--out-dir": "--output", "--overwrite": "--force", "--random-seed": "--seed",
}  # fmt: skip

#: Commands whose results depend on random numbers: they take --seed.
RANDOM = {"demo", "run", "eval", "calibrate"}

#: Commands that write only into a new folder of their own each time, so never replace anything.
NEW_FOLDER_EACH_TIME = {"demo", "run"}

#: Commands with a folder output (-o FOLDER): they put several files in it.
FOLDER_WRITERS = {"tasks", "eval", "calibrate", "study compare", "study tlx", "study use", "study alignment",
                  "demo", "run"}  # fmt: skip


def test_every_command_is_listed_in_docs_cli_md():
    from conftest import REPO_ROOT

    text = (REPO_ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    missing = [name for name in COMMANDS if f"`canalsa {name}`" not in text]
    assert not missing, f"docs/cli.md does not describe: {missing}"


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_no_synonym_of_a_shared_idea(name):
    used = set(_options(COMMANDS[name])) & set(SYNONYMS)
    assert not used, {option: f"use {SYNONYMS[option]}" for option in used}


def test_a_short_option_means_the_same_everywhere():
    meaning: dict[str, set[str]] = {}
    for command in COMMANDS.values():
        for p in command.params:
            if p.param_type_name != "option":
                continue
            shorts = [o for o in p.opts if not o.startswith("--")]
            longs = [o for o in p.opts if o.startswith("--")]
            for short in shorts:
                meaning.setdefault(short, set()).update(longs)
    assert {short: longs for short, longs in meaning.items() if len(longs) != 1} == {}
    assert meaning["-o"] == {"--output"}


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_writer_writes_to_output_and_has_force(name):
    options = _options(COMMANDS[name])
    if "--output" not in options:
        assert not {"-o", "--force"} & set(options), "--force and -o go with --output"
        return
    assert "-o" in options, "-o is the short form of --output"
    metavar = options["--output"].metavar
    assert metavar == ("FOLDER" if name in FOLDER_WRITERS else "FILE")
    if name in NEW_FOLDER_EACH_TIME:
        assert "--force" not in options
    else:
        assert "--force" in options, f"canalsa {name} writes files but cannot be told to overwrite them"


def test_the_known_writers_all_write_to_output():
    writers = {"build", "plot", "controls", "tasks", "record", "place", "refine", "eval", "calibrate", "study import-log",
               "study compare", "study tlx", "study use", "study alignment", "demo", "run"}  # fmt: skip
    assert {name for name in writers if "--output" not in _options(COMMANDS[name])} == set()


@pytest.mark.parametrize("name", sorted(RANDOM))
def test_commands_with_randomness_take_a_seed(name):
    seed = _options(COMMANDS[name]).get("--seed")
    assert seed is not None and seed.default == 0


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_shared_ideas_are_spelled_and_shown_alike(name):
    options = _options(COMMANDS[name])
    for long, metavar in (("--user", "SEAT"), ("--task", "TASK"), ("--mapping", "MAPPING"), ("--seed", "N"),
                          ("--condition", "CONDITION")):
        if long in options:
            assert options[long].metavar == metavar, long


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_deprecated_spellings_map_to_options_the_command_has(name):
    options = _options(COMMANDS[name])
    for old, new in DEPRECATED.get(name, {}).items():
        assert new in options and old not in options, (old, new)


def test_deprecated_table_names_real_commands():
    assert set(DEPRECATED) <= set(COMMANDS)


def test_help_shows_no_bool_and_the_duration_default(capsys):
    assert main(["demo", "--help"]) == 0
    text = capsys.readouterr().out
    assert "<bool>" not in text
    words = " ".join(text.split())
    assert re.search(r"--duration \S+ Simulated seconds to run\. \[default: \(none: until Ctrl-C", words)
    assert "auto: a connected gamepad" in words
    assert "[speech]" in text  # shown as typed, not eaten as markup


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_flags_have_no_type_in_help(name, capsys):
    assert main([*name.split(), "--help"]) == 0
    text = capsys.readouterr().out
    assert "<bool>" not in text


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_off_by_default_flags_have_no_negative_twin(name):
    """``--headless``, not ``--headless / --no-headless``: a ``--no-`` form only turns off what is on."""
    for p in COMMANDS[name].params:
        if getattr(p, "is_flag", False) and p.secondary_opts:
            assert p.default is True, (p.opts, p.secondary_opts)


def test_an_old_spelling_is_rewritten_with_one_note():
    notes = []
    args = renamed_options("eval", ["--view", "rear", "--tasks=relocation", "--view", "front", "--", "--out"], notes.append)
    assert args == ["--user", "rear", "--task=relocation", "--user", "front", "--", "--out"]
    assert len(notes) == 2 and "--view" in notes[0] and "--user" in notes[0]


def test_an_old_spelling_still_works_end_to_end(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["study", "alignment", "--mappings", "fixed,dynamic", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "'canalsa study alignment --mappings' is now --mapping" in captured.err
    assert (out / "alignment_relocation_front.md").is_file()
    text = (out / "alignment_relocation_front.md").read_text()
    assert "dynamic" in text and "view-aligned" not in text


def test_lists_repeat_or_take_commas():
    assert names_of(["painting,laundry", "relocation"]) == ("painting", "laundry", "relocation")
    assert names_of(None, ("a",)) == ("a",)
    assert names_of([" , "], ("a",)) == ("a",)


def test_eval_seats_one_for_all_or_per_task():
    from canalsa.errors import ConfigError
    from canalsa.evaluation.cli import _seats

    assert _seats(None) == {"relocation": "front", "painting": "rear", "laundry": "left"}
    assert _seats(["rear"]) == {"relocation": "rear", "painting": "rear", "laundry": "rear"}
    assert _seats(["rear", "painting=front"])["painting"] == "front"
    with pytest.raises(ConfigError, match="--user"):
        _seats(["rear,left"])


def test_study_writers_refuse_to_overwrite_without_force(tmp_path, capsys):
    out = tmp_path / "study"
    argv = ["study", "alignment", "--mapping", "dynamic", "-o", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    assert main(argv) == 1
    assert "--force" in capsys.readouterr().err
    assert main([*argv, "--force"]) == 0


def test_condition_names_the_cli_offers_are_the_conditions():
    from canalsa.evaluation.conditions import CONDITIONS
    from canalsa.vocabulary import CONDITION_NAMES

    assert tuple(CONDITIONS) == CONDITION_NAMES


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["eval", "--help"], ["study", "alignment", "--help"]])
def test_help_and_version_load_no_numpy(argv):
    """``--help`` lists every option's names without the modules that implement them (docs/cli.md)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from canalsa.cli import main\n"
        f"status = main({argv!r})\n"
        "heavy = sorted(m for m in ('numpy', 'scipy', 'numba', 'matplotlib', 'mujoco') if m in sys.modules)\n"
        "print(status, heavy, file=sys.stderr)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stderr.strip().splitlines()[-1] == "0 []", done.stderr
