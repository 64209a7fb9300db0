"""Writing files without losing anything: atomic replacement, run folders, writable checks.

Every file canalsa writes goes through :func:`atomic_open` (or :func:`write_bytes`,
:func:`write_text`, :func:`save_figure`): the content is written to a temporary file in the same
folder, flushed and fsynced, then renamed over the destination, and the folder is fsynced. A
full disk, a read-only folder or any other failure removes the temporary file and raises
:class:`~canalsa.errors.OutputError` with one line naming the file and the cause; the previous
file, if there was one, is untouched.

Runs write into a folder of their own (:func:`new_run_folder`), checked writable before the robot
moves (:func:`check_writable_folder`). :func:`check_new_output` refuses to overwrite a user's file
without ``--force`` and never lets an output replace one of the inputs.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import os
import secrets
from pathlib import Path
from typing import IO, Iterator, Sequence

from .errors import CanalsaError, ConfigError, OutputError

__all__ = [
    "os_error_cause",
    "read_user_text",
    "output_error",
    "atomic_open",
    "write_bytes",
    "write_text",
    "save_figure",
    "ensure_folder",
    "check_writable_folder",
    "check_new_output",
    "new_run_folder",
    "fresh_folder",
    "unused_path",
]

_CAUSES = {
    errno.ENOSPC: "disk full",
    errno.EDQUOT: "disk quota exceeded",
    errno.EROFS: "read-only file system",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.ENOTDIR: "a file is in the way of a folder",
    errno.EISDIR: "it is a folder",
    errno.EEXIST: "a file is in the way",
    errno.ENOENT: "the folder does not exist",
    errno.ENAMETOOLONG: "the name is too long",
}

_FIX = "Free some space, or choose a writable folder"

#: Bytes the writable check writes (one page: a full disk refuses it).
PROBE_BYTES = 4096


def os_error_cause(exc: OSError) -> str:
    """A short, plain cause of ``exc``: ``"disk full"``, ``"read-only file system"``, ..."""
    return _CAUSES.get(exc.errno, exc.strerror or type(exc).__name__)


def read_user_text(
    path: str | Path, kind: str, fix: str, error: type[CanalsaError] = ConfigError, encoding: str = "utf-8"
) -> str:
    """The text of a file the user named; one-line ``error`` if it is missing, a folder, unreadable, not text.

    Parameters
    ----------
    path : str or Path
    kind : str
        What the file should be, e.g. ``"input script"``, for the messages.
    fix : str
        What to do when it is missing or a folder, e.g. ``"Check the path given to --input script:FILE"``.
    error : CanalsaError subclass
        The exception raised (:class:`~canalsa.errors.ConfigError` by default).
    """
    path = Path(path)
    if path.is_dir():
        raise error(f"is a folder, not an {kind} file" if kind[0] in "aeiou" else f"is a folder, not a {kind} file",
                    str(path), fix)  # fmt: skip
    try:
        return path.read_text(encoding=encoding)
    except FileNotFoundError:
        raise error(f"no such {kind} file", str(path), fix) from None
    except UnicodeDecodeError as exc:
        raise error(f"is not UTF-8 text (byte {exc.start})", str(path), f"A {kind} is a text file") from None
    except OSError as exc:
        raise error(f"cannot read the {kind} ({os_error_cause(exc)})", str(path), fix) from None


def output_error(path: str | Path, exc: OSError, kept: bool = True) -> OutputError:
    """The one-line error for a failed write of ``path``.

    Parameters
    ----------
    path : str or Path
        The destination.
    exc : OSError
        What the system said.
    kept : bool
        Whether to say that the previous file is unchanged (true for atomic writes).
    """
    what = f"cannot write ({os_error_cause(exc)})"
    if kept and Path(path).is_file():
        what += "; the previous file is unchanged"
    return OutputError(what, str(path), _FIX)


def ensure_folder(folder: str | Path) -> Path:
    """Create ``folder`` and its parents if needed; returns it.

    Raises
    ------
    OutputError
        When a file is in the way, or the folder cannot be created (read-only, permissions).
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError("is a file, not a folder", str(folder), "Choose another folder, or move the file away")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError("a file is in the way of this folder", str(folder), "Choose another folder") from None
    except OSError as exc:
        raise OutputError(f"cannot create the folder ({os_error_cause(exc)})", str(folder), _FIX) from None
    return folder


def _fsync_folder(folder: Path) -> None:
    """Make a rename in ``folder`` durable (best effort: some file systems refuse)."""
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _remove(path: Path) -> None:
    with contextlib.suppress(OSError):
        path.unlink()


@contextlib.contextmanager
def atomic_open(
    path: str | Path, mode: str = "wb", encoding: str | None = None, newline: str | None = None
) -> Iterator[IO]:
    """Open ``path`` for writing so that it is replaced all at once, or not at all.

    Parameters
    ----------
    path : str or Path
        The destination; its folder is created.
    mode : str
        ``"wb"`` (bytes) or ``"w"`` (text).
    encoding, newline : str, optional
        As for :func:`open`, text mode only (``encoding`` defaults to UTF-8).

    Yields
    ------
    file object
        A temporary file in the same folder; renamed over ``path`` when the block ends
        without an exception.

    Raises
    ------
    OutputError
        When the file cannot be written (the temporary file is removed, ``path`` is unchanged).
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"atomic_open writes with mode 'wb' or 'w', not {mode!r}")
    path = Path(path)
    folder = ensure_folder(path.parent)
    if path.is_dir():
        raise OutputError("is a folder", str(path), "Give a file name inside it")
    temporary = folder / f".{path.name}.{secrets.token_hex(4)}.tmp"
    try:
        fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as exc:
        raise output_error(path, exc) from None
    try:
        text = mode == "w"
        with os.fdopen(fd, mode, encoding=(encoding or "utf-8") if text else None, newline=newline) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except OSError as exc:
        _remove(temporary)
        raise output_error(path, exc) from None
    except BaseException:
        _remove(temporary)
        raise
    _fsync_folder(folder)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Replace ``path`` with ``data`` atomically (see :func:`atomic_open`); returns the path."""
    with atomic_open(path, "wb") as handle:
        handle.write(data)
    return Path(path)


def write_text(path: str | Path, text: str) -> Path:
    """Replace ``path`` with UTF-8 ``text`` atomically (see :func:`atomic_open`); returns the path."""
    with atomic_open(path, "w") as handle:
        handle.write(text)
    return Path(path)


def save_figure(figure, path: str | Path, **savefig_options) -> Path:
    """Save a matplotlib ``figure`` atomically, in the format of the path's suffix.

    Raises
    ------
    OutputError
        For a suffix matplotlib cannot write, or when the file cannot be written.
    """
    path = Path(path)
    if path.is_dir():
        raise OutputError("is a folder", str(path), "Give an image file name inside it, e.g. canal.png")
    fmt = path.suffix.lstrip(".").lower()
    supported = figure.canvas.get_supported_filetypes()
    if fmt not in supported:
        raise OutputError(
            f"cannot draw an image as {path.suffix or 'a file without suffix'!r}",
            str(path),
            f"Use a name ending in {', '.join('.' + s for s in ('png', 'pdf', 'svg') if s in supported)}",
        )
    with atomic_open(path, "wb") as handle:
        figure.savefig(handle, format=fmt, **savefig_options)
    return path


def check_writable_folder(folder: str | Path) -> Path:
    """Create ``folder`` if needed and prove it writable: write, fsync and delete a probe file.

    Call it before anything irreversible (the robot moving, a long study) so that a read-only,
    full or misplaced output folder fails at once, not at the end.

    Raises
    ------
    OutputError
        When a file is in the way, the folder cannot be created, or the probe cannot be written.
    """
    folder = ensure_folder(folder)
    probe = folder / f".canalsa-probe-{secrets.token_hex(4)}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        try:
            os.write(fd, b"\0" * PROBE_BYTES)
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        raise OutputError(
            f"the output folder is not writable ({os_error_cause(exc)})", str(folder), _FIX + " with -o/--output"
        ) from None
    finally:
        _remove(probe)
    return folder


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def check_new_output(path: str | Path, force: bool = False, inputs: Sequence[str | Path] = ()) -> Path:
    """Refuse an output that would lose something: an input, a folder, or a file without ``force``.

    Parameters
    ----------
    path : str or Path
        Where the command will write.
    force : bool
        Whether the user allowed overwriting an existing file (``--force``).
    inputs : sequence of path
        The command's input files; the output may never be one of them, even with ``force``.

    Raises
    ------
    OutputError
        When ``path`` is one of ``inputs``, a folder, below a file, or exists and ``force`` is false.
    """
    path = Path(path)
    for source in inputs:
        if _same_file(path, Path(source)):
            raise OutputError(
                f"the output is the input file {source}", str(path), "Write to a new name, e.g. canal.npz"
            )
    if path.is_dir():
        raise OutputError("is a folder", str(path), "Give a file name inside it")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"{parent} is a file, not a folder", str(path), "Choose another folder")
            break
    if path.exists() and not force:
        raise OutputError("exists already", str(path), "Choose another name, or add --force to overwrite it")
    return path


def unused_path(path: str | Path) -> Path:
    """``path`` if nothing is there, else the first free ``stem-2.suffix``, ``stem-3.suffix``, ..."""
    path = Path(path)
    candidate, number = path, 1
    while candidate.exists() or candidate.is_symlink():
        number += 1
        candidate = path.with_name(f"{path.stem}-{number}{path.suffix}")
    return candidate


def fresh_folder(folder: str | Path) -> Path:
    """``folder`` if it is missing or empty, else the first missing or empty ``folder-2``, ``folder-3``, ...

    Raises :class:`~canalsa.errors.OutputError` when ``folder`` is a file. The folder is created and checked writable (:func:`check_writable_folder`), so that results
    of an earlier run are never overwritten and an unwritable folder fails before any work.
    """
    base = ensure_folder(folder)  # a file in the way fails here, not skipped
    candidate, number = base, 1
    while candidate.exists() and not (candidate.is_dir() and not any(candidate.iterdir())):
        number += 1
        candidate = base.with_name(f"{base.name}-{number}")
    return check_writable_folder(candidate)


def _safe_part(text: str) -> str:
    cleaned = "".join(c if c.isalnum() or c in "-_." else "-" for c in str(text)).strip(".")
    return cleaned or "run"


def new_run_folder(
    out: str | Path,
    name: str,
    layout: Sequence[str] | None = None,
    now: _dt.datetime | None = None,
) -> Path:
    """Create and return a folder of its own for one run, below ``out``; never an existing one.

    Parameters
    ----------
    out : str or Path
        The output folder given by the user (``-o/--output``).
    name : str
        What runs, e.g. the task (``relocation``) or the canal's file stem.
    layout : sequence of str, optional
        ``(participant, condition, task)``: the run goes to ``out/participant/condition/task``,
        the layout ``canalsa study import-log`` reads. Otherwise ``out/<local time>_<name>``,
        e.g. ``out/2026-12-17T10-31-02_relocation``.
    now : datetime, optional
        The time stamp (default: now, local time).

    Returns
    -------
    Path
        The new, empty folder; ``-2``, ``-3``, ... is appended when the name is taken.

    Raises
    ------
    OutputError
        When the folder cannot be created.
    """
    if layout:
        base = Path(out).joinpath(*(_safe_part(part) for part in layout))
    else:
        stamp = (now or _dt.datetime.now()).strftime("%Y-%m-%dT%H-%M-%S")
        base = Path(out) / f"{stamp}_{_safe_part(name)}"
    ensure_folder(base.parent)
    candidate, number = base, 1
    while True:
        try:
            candidate.mkdir()
            return candidate
        except FileExistsError:
            number += 1
            candidate = base.with_name(f"{base.name}-{number}")
        except OSError as exc:
            raise OutputError(f"cannot create the run folder ({os_error_cause(exc)})", str(candidate), _FIX) from None
