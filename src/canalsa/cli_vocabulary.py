"""The command line's vocabulary: one option name per idea, the same in every subcommand.

Each shared idea (where the user sits, the task, the mapping, the seed, where a command writes,
overwriting) has one option factory here, so every command spells it, explains it and shows
its default the same way; ``docs/cli.md`` has the table and ``tests/test_cli_vocabulary.py``
checks every command against it. Older spellings keep working: :class:`VocabularyGroup`
rewrites them to the current name and prints a one-line note (:data:`DEPRECATED`).

Options that take several names (``eval --task``, ``study alignment --mapping``) are repeated,
and each value may also be a comma-separated list: ``--task painting,laundry`` is
``--task painting --task laundry``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import typer
from typer.core import TyperGroup

from .vocabulary import VIEW_NAMES

__all__ = [
    "DEPRECATED",
    "VocabularyGroup",
    "renamed_options",
    "names_of",
    "checked_choice",
    "user_option",
    "task_option",
    "mapping_option",
    "seed_option",
    "force_option",
    "output_option",
    "folder_option",
]

#: Per command (as typed after ``canalsa``): deprecated option spelling -> its current name.
DEPRECATED: dict[str, dict[str, str]] = {
    "demo": {"--out": "--output"},
    "run": {"--scene": "--task", "--out": "--output"},
    "tasks": {"--out": "--output"},
    "eval": {"--view": "--user", "--seats": "--user", "--tasks": "--task", "--conditions": "--condition",
             "--out": "--output"},  # fmt: skip
    "calibrate": {"--tasks": "--task", "--out": "--output"},
    "study compare": {"--conditions": "--condition", "--out": "--output"},
    "study tlx": {"--conditions": "--condition", "--out": "--output"},
    "study use": {"--conditions": "--condition", "--out": "--output"},
    "study alignment": {"--mappings": "--mapping", "--out": "--output"},
}


def renamed_options(command: str, args: Sequence[str], note: Callable[[str], None]) -> list[str]:
    """``args`` of ``command`` with its deprecated option spellings replaced by the current ones.

    ``--old value`` and ``--old=value`` are both rewritten; nothing after ``--`` is touched.
    ``note`` receives one line per deprecated spelling used.
    """
    renames = DEPRECATED.get(command, {})
    rewritten: list[str] = []
    noted: set[str] = set()
    for index, arg in enumerate(args):
        if arg == "--":
            return rewritten + list(args[index:])
        option, equals, value = arg.partition("=")
        new = renames.get(option)
        if new is not None:
            if option not in noted:
                note(f"note: 'canalsa {command} {option}' is now {new} (the old spelling still works)")
                noted.add(option)
            arg = new + equals + value
        rewritten.append(arg)
    return rewritten


def _note(line: str) -> None:
    typer.echo(line, err=True)


class VocabularyGroup(TyperGroup):
    """A command group whose commands also accept their deprecated option spellings."""

    def resolve_command(self, ctx, args):  # noqa: D102 (click's)
        name, command, rest = super().resolve_command(ctx, args)
        if name is None:
            return name, command, rest
        path = " ".join([*ctx.command_path.split()[1:], name])
        return name, command, renamed_options(path, rest, _note)


def names_of(values: Iterable[str] | None, default: Sequence[str] = ()) -> tuple[str, ...]:
    """Repeated option values, each possibly comma-separated, as names in order (``default`` if none)."""
    names = tuple(part.strip() for value in values or () for part in value.split(",") if part.strip())
    return names or tuple(default)


def checked_choice(value: str, choices: Sequence[str], option: str, what: str) -> str:
    """``value`` in its canonical spelling (lower case, hyphens), if it is one of ``choices``.

    Raises
    ------
    ConfigError
        Naming the option as the user typed it: ``--task: unknown task 'kitchen'. Use one of ...``.
    """
    from .errors import ConfigError

    key = value.strip().lower().replace("_", "-")
    if key not in choices:
        raise ConfigError(f"unknown {what} {value!r}", option, f"Use one of {', '.join(choices)}")
    return key


_SEATS = ", ".join(VIEW_NAMES[:-1]) + " or " + VIEW_NAMES[-1]


def user_option(default: Any = "front", help: str = f"Where the user sits: {_SEATS}.") -> Any:
    """``--user SEAT``: where the user sits around the robot."""
    return typer.Option(default, "--user", metavar="SEAT", help=help)


def task_option(default: Any, help: str) -> Any:
    """``--task TASK``: a bundled study task (relocation, painting, laundry)."""
    return typer.Option(default, "--task", metavar="TASK", help=help)


def mapping_option(default: Any, help: str) -> Any:
    """``--mapping NAME``: an input mapping (:data:`canalsa.vocabulary.MAPPING_NAMES`)."""
    return typer.Option(default, "--mapping", metavar="MAPPING", help=help)


def seed_option(help: str) -> Any:
    """``--seed N``: the seed of everything random in the command (default 0: runs repeat)."""
    return typer.Option(0, "--seed", metavar="N", help=help)


def force_option(help: str = "Overwrite the output file if it exists.") -> Any:
    """``--force``: replace what the command would otherwise refuse to overwrite."""
    return typer.Option(False, "--force", help=help)


def output_option(help: str, default: Any = ...) -> Any:
    """``-o/--output FILE``: the one file a command writes (required unless ``default``)."""
    return typer.Option(default, "-o", "--output", metavar="FILE", help=help)


def folder_option(default: Path, help: str) -> Any:
    """``-o/--output FOLDER``: where a command that writes several files puts them."""
    return typer.Option(default, "-o", "--output", metavar="FOLDER", help=help)
