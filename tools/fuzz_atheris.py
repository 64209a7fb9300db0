"""Coverage-guided fuzzing of canalsa's loaders with atheris (optional, long-running, not in CI).

::

    pip install atheris
    mkdir corpus && cp src/canalsa/data/demos/relocation/demo1.csv corpus/
    python tools/fuzz_atheris.py csv corpus -atheris_runs=200000

The first argument names the loader: ``csv``, ``npz``, ``mat`` and ``bag`` (demonstration files
through :func:`canalsa.formats.load_demonstrations`), ``canal`` (:meth:`canalsa.core.canal.Canal.load`),
``profile`` (:func:`canalsa.devices.load_profile`) or ``config`` (:func:`canalsa.typed_config.config_from_toml`
for ``ControllerConfig`` and ``CanalConfig``); the rest goes to libFuzzer (a corpus folder, then
``-flag=value`` options). Each input is written to a file with the loader's suffix and loaded:
a :class:`~canalsa.errors.CanalsaError` with a message is a correct answer; any other exception
or a RuntimeWarning (an overflow that would give ``inf``) is a crash, which atheris reports
with the input that caused it. ``tests/test_fuzz_loaders.py`` checks the same in CI with
hypothesis; ``docs/safety.md`` lists the cases.
"""

from __future__ import annotations

import sys
import tempfile
import warnings
from pathlib import Path

import atheris

with atheris.instrument_imports(include=["canalsa"]):
    from canalsa.core.canal_config import CanalConfig
    from canalsa.core.canal import Canal
    from canalsa.typed_config import config_from_toml
    from canalsa.control import ControllerConfig
    from canalsa.devices import load_profile
    from canalsa.errors import CanalsaError
    from canalsa.formats import load_demonstrations


def _load_config(path: Path) -> None:
    config_from_toml(ControllerConfig, path, "controller")
    config_from_toml(CanalConfig, path, "canal")


#: Loader name -> (file suffix, loader).
TARGETS = {
    "csv": (".csv", load_demonstrations),
    "npz": (".npz", load_demonstrations),
    "mat": (".mat", load_demonstrations),
    "bag": (".bag", load_demonstrations),
    "canal": (".npz", Canal.load),
    "profile": (".toml", load_profile),
    "config": (".toml", _load_config),
}


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in TARGETS:
        sys.exit(f"usage: python tools/fuzz_atheris.py {{{','.join(TARGETS)}}} [CORPUS] [-libfuzzer_flag=value ...]")
    suffix, load = TARGETS[sys.argv.pop(1)]
    path = Path(tempfile.mkdtemp(prefix="canalsa-fuzz-")) / f"input{suffix}"

    def one_input(data: bytes) -> None:
        path.write_bytes(data)
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            try:
                load(path)
            except CanalsaError as exc:
                if not str(exc).strip():
                    raise AssertionError(f"{type(exc).__name__} without a message") from exc

    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
