"""The canal file: an ``.npz`` archive with a format marker, a schema version and the arrays.

**Schema 2**: the arrays of :data:`CANAL_ARRAYS` (plus ``gripper`` and ``demonstrations`` when the
canal has them), a ``canalsa_format`` marker, the ``schema_version`` and ``meta_json`` (the typed
:class:`~canalsa.core.canal_config.CanalConfig` and the provenance). The same canal always gives
the same bytes: no clock readings in the provenance, and fixed timestamps in the archive.
Schema-1 files (whose configuration could be an incomplete dictionary) still load; missing
settings take their defaults. :meth:`Canal.save <canalsa.core.canal.Canal.save>` and
:meth:`Canal.load <canalsa.core.canal.Canal.load>` are the way in.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, TypeVar

import numpy as np

from ..errors import CanalFileError, ConfigError
from ..files import atomic_open
from ..typed_config import config_from_mapping, config_to_dict
from .canal_config import CanalConfig

if TYPE_CHECKING:
    from .canal import Canal

__all__ = ["CANAL_SCHEMA_VERSION", "READABLE_SCHEMA_VERSIONS", "CANAL_ARRAYS", "write_canal", "read_canal"]

T = TypeVar("T")

#: Version of the ``.npz`` layout written by :func:`write_canal` (2: typed configuration).
CANAL_SCHEMA_VERSION = 2

#: Schema versions :func:`read_canal` reads.
READABLE_SCHEMA_VERSIONS = (1, 2)

#: Timestamp of every member of a canal archive, so that equal canals give equal bytes.
_ARCHIVE_TIME = (1980, 1, 1, 0, 0, 0)

_FORMAT_MARKER = "canalsa-canal"

#: The arrays every canal file holds, one per :class:`~canalsa.core.canal.Canal` field.
CANAL_ARRAYS = (
    "s",
    "centers",
    "tangents",
    "radii",
    "x_axes",
    "y_axes",
    "handedness",
    "orientations",
    "orientation_spread",
)


def write_canal(canal: Canal, path: str | Path) -> Path:
    """Write ``canal`` to the ``.npz`` file ``path``, atomically; returns the path.

    Raises
    ------
    OutputError
        When the file cannot be written (the previous file, if any, is unchanged).
    """
    path = Path(path)
    arrays = {name: getattr(canal, name) for name in CANAL_ARRAYS}
    if canal.gripper is not None:
        arrays["gripper"] = canal.gripper
    if canal.demonstrations is not None:
        arrays["demonstrations"] = canal.demonstrations
    meta = {"config": config_to_dict(canal.config), "provenance": canal.provenance}
    with atomic_open(path, "wb") as handle:
        _write_npz(
            handle,
            {
                "canalsa_format": np.array(_FORMAT_MARKER),
                "schema_version": np.array(CANAL_SCHEMA_VERSION),
                "meta_json": np.array(json.dumps(meta, default=_json_default)),
                **arrays,
            },
        )
    return path


def read_canal(path: str | Path, make: Callable[..., T]) -> T:
    """Read a canal file written by :func:`write_canal`.

    Parameters
    ----------
    path : str or Path
        The ``.npz`` file.
    make : callable
        Called with the canal's fields as keywords (:class:`~canalsa.core.canal.Canal` itself);
        a :class:`CanalFileError` or ``ValueError`` it raises is reported against ``path``.

    Raises
    ------
    CanalFileError
        When the file is missing, not an ``.npz``, not a canalsa canal, of another schema
        version, or has inconsistent fields.
    """
    path = Path(path)
    if path.is_dir():
        raise CanalFileError("is a folder, not a canal file", str(path), "Give the .npz file 'canalsa build' wrote")
    if not path.is_file():
        raise CanalFileError("no such file", str(path), "Build one with 'canalsa build DEMO... -o CANAL.npz'")
    _check_is_zip(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            if "canalsa_format" not in data.files:
                return _from_contents({}, path, make)
            contents = {key: data[key] for key in data.files}
    except CanalFileError:
        raise
    except ValueError as exc:
        if "pickle" not in str(exc) and "Object arrays" not in str(exc):
            raise CanalFileError(f"not a readable .npz file ({exc})", str(path), "Rebuild it with 'canalsa build'") from None
        raise CanalFileError(
            "holds Python objects (pickled arrays), which canalsa never loads",
            str(path),
            "A canal holds only numbers; rebuild it with 'canalsa build'",
        ) from None
    except Exception as exc:  # any parser failure (zip, zlib, npy header, ...) means an unreadable file
        raise CanalFileError(
            f"not a readable .npz file ({type(exc).__name__}: {exc})",
            str(path),
            "The file is corrupt or not a canal; rebuild it with 'canalsa build'",
        ) from None
    return _from_contents(contents, path, make)


def _from_contents(contents: dict, path: Path, make: Callable[..., T]) -> T:
    marker = contents.get("canalsa_format")
    if marker is None or str(marker) != _FORMAT_MARKER:
        raise CanalFileError(
            "this .npz file is not a canalsa canal (no 'canalsa_format' marker)",
            str(path),
            "Demonstration files are built into canals with 'canalsa build'",
        )
    raw = contents.get("schema_version", np.array(-1))
    version = int(raw) if raw.shape == () and np.issubdtype(raw.dtype, np.integer) else repr(raw)
    if version not in READABLE_SCHEMA_VERSIONS:
        raise CanalFileError(
            f"canal schema version {version} is not supported (this canalsa reads {list(READABLE_SCHEMA_VERSIONS)})",
            str(path),
            "Rebuild the canal from its demonstrations with this version of canalsa",
        )
    missing = [name for name in CANAL_ARRAYS + ("meta_json",) if name not in contents]
    if missing:
        raise CanalFileError(f"missing fields {missing}", str(path), "Rebuild the canal with 'canalsa build'")
    unreal = [name for name in (*CANAL_ARRAYS, "gripper", "demonstrations") if name in contents
              and contents[name].dtype.kind not in "biuf"]  # fmt: skip
    if unreal or not np.isin(contents["handedness"], (-1, 1)).all():
        what = f"fields {unreal} do not hold real numbers" if unreal else "handedness is not +1 or -1 everywhere"
        raise CanalFileError(what, str(path), "Rebuild the canal with 'canalsa build'")
    try:
        meta = json.loads(str(contents["meta_json"]))
        arrays = {name: contents[name] for name in CANAL_ARRAYS}
        return make(
            **arrays,
            gripper=contents.get("gripper"),
            demonstrations=contents.get("demonstrations"),
            config=config_from_mapping(CanalConfig, meta.get("config", {}), "the canal's config"),
            provenance=dict(meta.get("provenance", {})),
        )
    except CanalFileError as exc:
        raise CanalFileError(exc.what, str(path), "Rebuild the canal with 'canalsa build'") from None
    except ConfigError as exc:  # the stored configuration
        what = f"{exc.where}: {exc.what}" if exc.where else exc.what
        raise CanalFileError(what, str(path), "Rebuild the canal with 'canalsa build'") from None
    except (ValueError, TypeError, AttributeError) as exc:
        raise CanalFileError(f"inconsistent contents ({exc})", str(path), "Rebuild the canal") from None


_ZIP_MAGIC = b"PK\x03\x04"


def _check_is_zip(path: Path) -> None:
    """Refuse at once a file that is not a zip archive (an ``.npz``), e.g. a CSV demonstration."""
    try:
        with path.open("rb") as handle:
            head = handle.read(len(_ZIP_MAGIC))
    except OSError as exc:
        raise CanalFileError(f"cannot read the file ({exc.strerror})", str(path), "Check its permissions") from None
    if head == _ZIP_MAGIC:
        return
    demo = path.suffix.lower() in (".csv", ".mat", ".bag", ".db3", ".mcap")
    raise CanalFileError(
        f"is not a canal (an .npz archive){': it looks like a demonstration' if demo else ''}",
        str(path),
        "Build a canal from demonstrations with 'canalsa build DEMO1 DEMO2 -o canal.npz' and pass that",
    )


def _write_npz(handle: Any, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` as a compressed ``.npz`` archive to the binary file ``handle``.

    Like ``numpy.savez_compressed``, but every member has the same fixed timestamp, so the
    bytes depend on the arrays alone.
    """
    with zipfile.ZipFile(handle, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, array in arrays.items():
            member = zipfile.ZipInfo(f"{name}.npy", date_time=_ARCHIVE_TIME)
            member.compress_type = zipfile.ZIP_DEFLATED
            buffer = io.BytesIO()
            np.lib.format.write_array(buffer, np.asanyarray(array), allow_pickle=False)
            archive.writestr(member, buffer.getvalue())


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot store {type(value).__name__} in canal metadata")


