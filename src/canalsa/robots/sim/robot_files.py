"""A robot model file (URDF or MJCF) loaded into a ``mujoco.MjSpec``: mesh paths made absolute,
every link kept as its own body."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco

from ...errors import FormatError

__all__ = ["load_robot_spec"]


def _resolve_mesh_path(filename: str, urdf_dir: Path) -> Path | None:
    """Find a URDF mesh file: ``package://pkg/rest``, ``file://...``, absolute or relative."""
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    if not filename.startswith("package://"):
        path = Path(filename)
        path = path if path.is_absolute() else urdf_dir / path
        return path if path.is_file() else None
    rest = filename[len("package://") :]
    without_package = rest.split("/", 1)[1] if "/" in rest else rest
    for folder in (urdf_dir, *list(urdf_dir.parents)[:3]):
        for candidate in (folder / rest, folder / without_package):
            if candidate.is_file():
                return candidate
    return None


def _urdf_for_mujoco(path: Path) -> str:
    """URDF text with absolute mesh paths and MuJoCo compiler settings that keep every link."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise FormatError(f"not a valid XML file ({exc})", str(path), "Check the URDF file") from None
    if root.tag != "robot":
        raise FormatError(f"root element is <{root.tag}>, not <robot>", str(path), "Give a URDF or an MJCF file")
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename", "")
        resolved = _resolve_mesh_path(filename, path.parent)
        if resolved is None:
            raise FormatError(f"mesh file {filename!r} not found", str(path), "Fix the URDF's mesh paths")
        mesh.set("filename", str(resolved.resolve()))
    extension = root.find("mujoco")
    if extension is None:
        extension = ET.SubElement(root, "mujoco")
    compiler = extension.find("compiler")
    if compiler is None:
        compiler = ET.SubElement(extension, "compiler")
    compiler.attrib.update({"discardvisual": "false", "fusestatic": "false", "strippath": "false"})
    return ET.tostring(root, encoding="unicode")


def load_robot_spec(path: str | Path) -> tuple[mujoco.MjSpec, bool]:
    """Load a robot model file into a spec.

    Parameters
    ----------
    path : str or Path
        A URDF (suffix ``.urdf``) or an MJCF file.

    Returns
    -------
    spec : mujoco.MjSpec
    from_urdf : bool
        True for a URDF (collision geoms are then separated by :func:`build_spec`).

    Raises
    ------
    FormatError
        If the file is missing or MuJoCo cannot parse it.
    """
    path = Path(path)
    if not path.is_file():
        raise FormatError("robot model file not found", str(path), "Give the path of a URDF or MJCF file")
    from_urdf = path.suffix.lower() == ".urdf"
    try:
        spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(path)) if from_urdf else mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise FormatError(f"MuJoCo cannot parse the robot model ({exc})", str(path), "Check the file") from None
    return spec, from_urdf
