"""Reading TLGC .mat files: files written here with scipy, and the real TLGC data when present."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from canalsa.errors import DemonstrationError, FormatError
from canalsa.formats import detect_format, load_demonstrations

REPO_ROOT = Path(__file__).resolve().parents[1]
TLGC_DATA = REPO_ROOT.parent / "shared" / "data" / "tlgc"


def curve(n: int, shift: float) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)
    return np.column_stack([s, np.sin(3 * s) + shift, 0.5 * s**2])


def write_mat(path: Path, cells: list[np.ndarray], **variables) -> Path:
    cell_array = np.empty((1, len(cells)), dtype=object)
    for index, cell in enumerate(cells):
        cell_array[0, index] = cell
    scipy.io.savemat(path, {"smoothData": cell_array, **variables})
    return path


def test_cells_become_demonstrations_with_indexed_sources(tmp_path):
    path = write_mat(tmp_path / "task.mat", [curve(40, 0.0), curve(30, 0.1).T, curve(50, 0.2)], idx=np.array([[3, 4]]))
    assert detect_format(path) == "tlgc-mat"
    demos = load_demonstrations(path)
    assert [d.source for d in demos] == [f"{path}[{k}]" for k in range(3)]
    assert [d.n_samples for d in demos] == [40, 30, 50]
    np.testing.assert_array_equal(demos[1].positions, curve(30, 0.1))  # stored transposed (3, T)
    np.testing.assert_array_equal(demos[2].positions, curve(50, 0.2))
    assert not any(d.orientation_given for d in demos)
    assert all(d.times is None and d.gripper is None for d in demos)


def test_missing_variable_lists_what_the_file_has(tmp_path):
    path = tmp_path / "other.mat"
    scipy.io.savemat(path, {"trajectories": curve(20, 0.0)})
    with pytest.raises(FormatError, match=re.escape("no variable 'smoothData' (the file has ['trajectories'])")):
        load_demonstrations(path)


def test_smooth_data_that_is_not_a_cell_array(tmp_path):
    path = tmp_path / "matrix.mat"
    scipy.io.savemat(path, {"smoothData": curve(20, 0.0)})
    with pytest.raises(FormatError, match="not a non-empty cell array"):
        load_demonstrations(path)


def test_cell_of_wrong_shape_names_its_index(tmp_path):
    path = write_mat(tmp_path / "task.mat", [curve(20, 0.0), np.zeros((20, 2))])
    with pytest.raises(FormatError, match=re.escape(f"{path}[1]: smoothData has shape (20, 2), expected (T, 3)")):
        load_demonstrations(path)


def test_unusable_cell_is_a_demonstration_error_naming_its_index(tmp_path):
    broken = curve(20, 0.0)
    broken[7, 2] = np.nan
    path = write_mat(tmp_path / "task.mat", [curve(20, 0.0), broken])
    with pytest.raises(DemonstrationError, match=re.escape(f"{path}[1], sample 7: position is NaN")):
        load_demonstrations(path)


@pytest.mark.parametrize("fraction", [0.0, 0.2, 0.6, 0.95])
def test_truncated_mat(tmp_path, fraction):
    path = write_mat(tmp_path / "task.mat", [curve(40, 0.0), curve(40, 0.1)])
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(FormatError, match=re.escape(f"{path}: cannot read as a MATLAB file")):
        load_demonstrations(path, format="tlgc-mat")


def test_matlab_v73_file_says_how_to_resave(tmp_path):
    path = tmp_path / "task.mat"
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64".ljust(116) + b"\x00" * 8 + b"\x00\x02IM"
    path.write_bytes(header + b"\x00" * 512)
    assert detect_format(path) == "tlgc-mat"
    with pytest.raises(FormatError, match=re.escape("MATLAB v7.3 file, which scipy cannot read. Save it again")):
        load_demonstrations(path)


@pytest.mark.parametrize("name", ["alpha", "needle_threading", "pick_place", "reaching1", "synthetic0"])
def test_real_tlgc_files(name):
    path = TLGC_DATA / f"{name}.mat"
    if not path.exists():
        pytest.skip(f"TLGC reference data not found at {TLGC_DATA} (a fresh clone has no ../shared/)")
    demos = load_demonstrations(path)
    assert len(demos) >= 3
    assert [d.source for d in demos] == [f"{path}[{k}]" for k in range(len(demos))]
    expected_samples = 300 if name == "synthetic0" else 1500
    assert all(d.n_samples == expected_samples for d in demos)
    assert all(0.1 < d.extent < 5.0 for d in demos)
    assert not any(d.orientation_given for d in demos)
    # Same values as scipy gives, read as given (no unit conversion, no trimming).
    raw = scipy.io.loadmat(path)["smoothData"][0, 0]
    np.testing.assert_array_equal(demos[0].positions, raw)
