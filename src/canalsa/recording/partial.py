"""A recording streamed to disk as it is made, so that Ctrl-C, a full disk or an error lose nothing.

:class:`PartialRecording` writes each stored sample as one line of a canalsa demonstration CSV
(:mod:`canalsa.formats.native_csv`) next to the output, named ``<output stem>.partial.csv`` (or
``.partial-2.csv``, ... so that no existing file is touched). The file is valid after every
line: ``canalsa build`` reads it as it is. When the recording is saved, the partial file is
deleted; when anything goes wrong, it stays and the command says where.

A write that fails (a full disk) is cut back to the last whole line, so the file stays valid;
later samples are kept in memory only, and :attr:`PartialRecording.error` says why.
"""

from __future__ import annotations

import contextlib
import os
import threading
from pathlib import Path

import numpy as np

from ..errors import OutputError
from ..files import os_error_cause, unused_path
from ..formats.native_csv import CSV_COMMENT, csv_columns, csv_line

__all__ = ["PartialRecording"]

#: Lines between two fsyncs of the partial file (its data survives a power cut up to there).
SYNC_EVERY = 200


class PartialRecording:
    """Streams recorded samples to ``<output stem>.partial.csv`` beside ``output``.

    Parameters
    ----------
    output : Path
        Where the finished recording will be saved.
    with_gripper : bool
        Whether samples carry a gripper closure.

    Attributes
    ----------
    path : Path
        The partial file (never an existing file).
    samples : int
        Samples written to it.
    error : OutputError or None
        Why writing stopped (a full disk), or None.

    Raises
    ------
    OutputError
        When the partial file cannot be created.
    """

    def __init__(self, output: Path, with_gripper: bool):
        output = Path(output)
        self.path = unused_path(output.with_name(f"{output.stem}.partial.csv"))
        self.samples = 0
        self.error: OutputError | None = None
        self._written = 0
        self._lock = threading.Lock()  # samples may come from a subscriber thread
        try:
            self._fd: int | None = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except OSError as exc:
            raise OutputError(f"cannot start the recording file ({os_error_cause(exc)})", str(self.path),
                              "Free some space, or record into a writable folder") from None  # fmt: skip
        header = f"{CSV_COMMENT}\n{','.join(csv_columns(True, True, with_gripper))}\n"
        self._write(header.encode())

    def write(self, t: float, position: np.ndarray, orientation: np.ndarray, gripper: float | None) -> None:
        """Append one sample (see :data:`~canalsa.recording.recorder.SampleSink`); never raises."""
        values = [t, *position, *orientation, *([] if gripper is None else [gripper])]
        with self._lock:
            if self._write((csv_line(values) + "\n").encode()):
                self.samples += 1
                if self.samples % SYNC_EVERY == 0:
                    with contextlib.suppress(OSError):
                        os.fsync(self._fd)

    def _write(self, data: bytes) -> bool:
        """Write all of ``data`` or nothing (cut back to the last whole line); whether it was written."""
        if self._fd is None or self.error is not None:
            return False
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as exc:
            with contextlib.suppress(OSError):
                os.ftruncate(self._fd, self._written)
            self.error = OutputError(
                f"cannot write the recording file ({os_error_cause(exc)}); it keeps the first "
                f"{self.samples} samples, the rest is kept in memory",
                str(self.path),
                "Free some space",
            )
            return False
        self._written += len(data)
        return True

    def close(self) -> None:
        """Flush the file to disk and close it (it stays); later samples are not written."""
        with self._lock:
            if self._fd is not None:
                with contextlib.suppress(OSError):
                    os.fsync(self._fd)
                os.close(self._fd)
                self._fd = None

    def discard(self) -> None:
        """Close and delete the file: the recording was saved (or holds nothing worth keeping)."""
        self.close()
        with contextlib.suppress(OSError):
            self.path.unlink()
