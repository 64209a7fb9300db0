"""The robot model the viewer shows: the bundled Franka Panda URDF and a URDF loaded with its meshes."""

from __future__ import annotations

import importlib.util
from functools import partial
from pathlib import Path

import yourdfpy

from ..errors import FormatError

__all__ = ["default_urdf_path", "load_urdf"]


def default_urdf_path() -> Path | None:
    """The Franka Panda URDF of ``pybullet_data`` (in the ``pybullet`` wheel), or None if absent."""
    spec = importlib.util.find_spec("pybullet_data")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(list(spec.submodule_search_locations)[0]) / "franka_panda" / "panda.urdf"
    return path if path.is_file() else None


def _mesh_filename(fname: str, urdf_dir: Path) -> str:
    """Resolve a URDF mesh path: ``package://pkg/rest`` (beside the URDF, with or without
    ``pkg``), ``file://``, absolute or relative to the URDF. yourdfpy passes ``fname``."""
    filename = fname
    for prefix in ("file://", "package://"):
        if filename.startswith(prefix):
            rest = filename[len(prefix) :]
            break
    else:
        rest = filename
    candidates = [Path(rest), urdf_dir / rest]
    if filename.startswith("package://") and "/" in rest:
        candidates.append(urdf_dir / rest.split("/", 1)[1])
    for candidate in candidates:
        if candidate.is_file():
            return str(candidate)
    raise FormatError(f"mesh file {filename!r} not found", str(urdf_dir), "Put the meshes beside the URDF or fix its paths")


def load_urdf(path: str | Path) -> yourdfpy.URDF:
    """Load a URDF with its visual meshes for display.

    Raises
    ------
    FormatError
        If the file is missing, is not a URDF, or a mesh cannot be found.
    """
    path = Path(path)
    if not path.is_file():
        raise FormatError("no such URDF file", str(path), "Check the path, or leave urdf=None for the default robot")
    try:
        return yourdfpy.URDF.load(
            str(path),
            build_collision_scene_graph=False,
            load_collision_meshes=False,
            filename_handler=partial(_mesh_filename, urdf_dir=path.parent),
        )
    except FormatError:
        raise
    except Exception as exc:  # yourdfpy raises bare exceptions of several kinds on bad files
        raise FormatError(f"cannot read the URDF ({exc})", str(path), "Check that it is a valid URDF file") from None
