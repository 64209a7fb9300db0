"""Write the bundled demonstrations of the study tasks.

Run from the repository root after changing the generator or a scene::

    python tools/make_task_demos.py

It overwrites ``src/canalsa/data/demos/<task>/demo1.csv`` and ``demo2.csv`` for every task with
:func:`canalsa.tasks.generate_demonstrations` at seed :data:`canalsa.tasks.BUNDLED_SEED`.
``--output DIR`` writes the same files under another folder instead.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from canalsa.formats import save_demonstration
from canalsa.tasks import BUNDLED_FILE_NAMES, BUNDLED_SEED, TASKS, generate_demonstrations

DEFAULT_OUTPUT = Path(__file__).resolve().parents[1] / "src" / "canalsa" / "data" / "demos"


def write_task_demonstrations(output: Path) -> list[Path]:
    """Generate every task's demonstrations and write them as ``output/<task>/demo<k>.csv``."""
    written = []
    for task in TASKS:
        folder = output / task
        folder.mkdir(parents=True, exist_ok=True)
        demos = generate_demonstrations(task, seed=BUNDLED_SEED)
        for name, demo in zip(BUNDLED_FILE_NAMES, demos, strict=True):
            save_demonstration(demo, folder / name)
            written.append(folder / name)
    return written


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Write the bundled demonstrations of the study tasks.")
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="folder to write <task>/demo<k>.csv into")
    args = parser.parse_args(argv)
    for path in write_task_demonstrations(args.output):
        print(path)


if __name__ == "__main__":
    main()
