"""``python -m canalsa`` and the ``canalsa`` console script.

The SIGINT and SIGTERM handlers (:mod:`canalsa.stop_signals`) are installed before the command
line's imports, so a signal during them also ends the command with one line and status 130/143.
"""

import sys

from .stop_signals import Interrupted, StopSignals


def console_main() -> int:
    """Install the stop signals, import the command line and run it; returns the exit status.

    Once the command has ended, SIGINT and SIGTERM are ignored: a repeated signal on the way
    out cannot kill the process with another status.
    """
    if sys.argv[1:] == ["--version"]:  # answered without the command line's imports (typer, rich)
        from ._version import version_line

        print(version_line())
        return 0
    signals = StopSignals(ends_command=True).install()
    try:
        from .cli import main

        return main(signals=signals)
    except Interrupted as exc:  # during the imports (main() reports the later ones itself)
        print(exc.message, file=sys.stderr)
        return exc.exit_status
    finally:
        signals.ignore_from_now()


if __name__ == "__main__":
    sys.exit(console_main())
