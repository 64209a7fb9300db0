"""Wavefront OBJ meshes split by material, for robot models whose visual meshes have several parts.

MuJoCo's OBJ reader keeps only the first object (``o``) of a file and ignores ``.mtl`` colours.
The Panda's visual meshes in ``pybullet_data`` have up to 17 objects with different materials
(white shells, dark grey joints, the blue status ring), so :func:`read_obj_parts` reads the whole
file and returns one triangle mesh per material with the material's diffuse colour ``Kd``.
Texture coordinates are dropped (MuJoCo draws the colours, not the texture atlas).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ...errors import FormatError

__all__ = ["MeshPart", "read_obj_parts"]

_DEFAULT_RGBA = (0.9, 0.9, 0.9, 1.0)


@dataclass(frozen=True, eq=False)
class MeshPart:
    """The faces of one material of an OBJ file, as a self-contained triangle mesh.

    Parameters
    ----------
    material : str
        Material name (``usemtl``), ``""`` for faces before any ``usemtl``.
    rgba : tuple of 4 floats
        Diffuse colour ``Kd`` and opacity ``d`` of the material, in [0, 1].
    vertices : ndarray, shape (V, 3)
        Vertex positions used by these faces, in the file's units.
    faces : ndarray, shape (F, 3), int
        Triangles, indices into ``vertices`` (polygons are split into fans).
    normals : ndarray, shape (N, 3)
        Normals used by these faces (N = 0 if the file has none).
    face_normals : ndarray, shape (F, 3), int
        Normal index of each triangle corner, into ``normals``; shape (0, 3) without normals.
    """

    material: str
    rgba: tuple[float, float, float, float]
    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    face_normals: np.ndarray


def _read_materials(path: Path) -> dict[str, tuple[float, float, float, float]]:
    colours: dict[str, list[float]] = {}
    name = None
    for line in path.read_text(errors="replace").splitlines():
        words = line.split()
        if len(words) >= 2 and words[0] == "newmtl":
            name = words[1]
            colours[name] = list(_DEFAULT_RGBA)
        elif name is not None and len(words) >= 4 and words[0] == "Kd":
            colours[name][:3] = [float(w) for w in words[1:4]]
        elif name is not None and len(words) >= 2 and words[0] == "d":
            colours[name][3] = float(words[1])
    return {key: tuple(np.clip(value, 0.0, 1.0)) for key, value in colours.items()}


def _corner(token: str, n_vertices: int, n_normals: int) -> tuple[int, int]:
    """Zero-based (vertex, normal) indices of one face corner ``v``, ``v/t``, ``v//n`` or ``v/t/n``."""
    fields = token.split("/")
    vertex = int(fields[0])
    normal = int(fields[2]) if len(fields) > 2 and fields[2] else 0
    vertex = vertex - 1 if vertex > 0 else n_vertices + vertex
    normal = normal - 1 if normal > 0 else (n_normals + normal if normal < 0 else -1)
    return vertex, normal


def _compact(indices: np.ndarray, values: list[list[float]]) -> tuple[np.ndarray, np.ndarray]:
    used, remapped = np.unique(indices, return_inverse=True)
    return np.asarray(values, dtype=float)[used].reshape(-1, 3), remapped.reshape(indices.shape)


def read_obj_parts(path: str | Path) -> tuple[MeshPart, ...]:
    """Read an OBJ file as one triangle mesh per material (cached per path: read once per process).

    Parameters
    ----------
    path : str or Path
        The ``.obj`` file; its ``mtllib`` (beside it) gives the colours.

    Returns
    -------
    tuple of MeshPart
        In order of first use of each material; materials without faces are left out. Their
        arrays are read-only.

    Raises
    ------
    FormatError
        If a face refers to a missing vertex or normal, or a number cannot be read.
    """
    return _read_obj_parts(Path(path).resolve())


@lru_cache(maxsize=64)
def _read_obj_parts(path: Path) -> tuple[MeshPart, ...]:
    vertices: list[list[float]] = []
    normals: list[list[float]] = []
    corners: dict[str, list[tuple[int, int]]] = {}
    colours: dict[str, tuple[float, float, float, float]] = {}
    material = ""
    try:
        for line_number, line in enumerate(path.read_text(errors="replace").splitlines(), start=1):
            words = line.split()
            if not words:
                continue
            if words[0] == "v":
                vertices.append([float(w) for w in words[1:4]])
            elif words[0] == "vn":
                normals.append([float(w) for w in words[1:4]])
            elif words[0] == "usemtl":
                material = words[1] if len(words) > 1 else ""
            elif words[0] == "mtllib" and len(words) > 1 and (path.parent / words[1]).is_file():
                colours.update(_read_materials(path.parent / words[1]))
            elif words[0] == "f":
                polygon = [_corner(token, len(vertices), len(normals)) for token in words[1:]]
                triangles = corners.setdefault(material, [])
                for k in range(1, len(polygon) - 1):
                    triangles.extend((polygon[0], polygon[k], polygon[k + 1]))
    except (ValueError, IndexError) as exc:
        raise FormatError(f"cannot read OBJ line {line_number} ({exc})", str(path), "Check the mesh file") from None
    parts = []
    for name, triangle_corners in corners.items():
        indices = np.asarray(triangle_corners, dtype=int).reshape(-1, 3, 2)
        if indices[..., 0].max() >= len(vertices) or indices[..., 0].min() < 0 or indices[..., 1].max() >= len(normals):
            what = f"a face of material {name!r} refers to a missing vertex or normal"
            raise FormatError(what, str(path), "Fix the mesh file")
        part_vertices, faces = _compact(indices[..., 0], vertices)
        if (indices[..., 1] >= 0).all() and normals:
            part_normals, face_normals = _compact(indices[..., 1], normals)
        else:
            part_normals, face_normals = np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
        arrays = [part_vertices, faces, part_normals, face_normals]
        for array in arrays:
            array.flags.writeable = False
        parts.append(MeshPart(name, colours.get(name, _DEFAULT_RGBA), *arrays))
    return tuple(parts)
