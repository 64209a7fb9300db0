"""End-to-end runs of the ``canalsa`` command on every demonstration format."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import scipy.io

from canalsa import Canal, Demonstration, save_demonstration
from canalsa.cli import main, smoothing_margin_summary, smoothing_radius_summary
from canalsa.core.geometry import quaternions_xyzw_to_wxyz

from test_build import human_demo


def run(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg", COLUMNS="120")
    command = [sys.executable, "-m", "canalsa", *args]
    return subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)  # a hang guard only


@pytest.fixture
def csv_demos(tmp_path):
    paths = [tmp_path / "demo1.csv", tmp_path / "demo2.csv"]
    save_demonstration(human_demo(1, 500), paths[0])
    save_demonstration(human_demo(2, 450, lateral=0.04), paths[1])
    return paths


def test_build_info_plot_from_csv(tmp_path, csv_demos):
    canal_path = tmp_path / "canal.npz"
    result = run("build", *map(str, csv_demos), "-o", str(canal_path), "--spacing", "0.01")
    assert result.returncode == 0, result.stderr
    for expected in ("read 2 demonstrations", "(canalsa CSV)", "samples in", "500 + 450", "aligned",
                     "mm apart on average", "disks", "length", "radius", "radius lowered", "disks apart", "margin kept",
                     "computed in"):  # fmt: skip
        assert expected in result.stdout
    canal = Canal.load(canal_path)
    assert canal.spacing == pytest.approx(0.01, rel=0.02)

    info = run("info", str(canal_path))
    assert info.returncode == 0 and f"{canal.n_disks} (" in info.stdout

    image = tmp_path / "canal.png"
    plotted = run("plot", str(canal_path), "-o", str(image))
    assert plotted.returncode == 0, plotted.stderr
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and image.stat().st_size > 20_000


def test_build_of_millimetre_demonstrations_fails_in_one_line_naming_the_unit(tmp_path, capsys):
    paths = [tmp_path / "mm1.csv", tmp_path / "mm2.csv"]
    for path, demo in zip(paths, (human_demo(1, 500), human_demo(2, 450, lateral=0.04))):
        save_demonstration(Demonstration(demo.positions * 1000.0, demo.orientations, demo.gripper, demo.times), path)
    assert main(["build", *map(str, paths), "-o", str(tmp_path / "c.npz")]) == 1
    message = capsys.readouterr().err.strip()
    assert "millimetres" in message and "divide them by 1000" in message and "mm1.csv" in message
    assert not (tmp_path / "c.npz").exists()


def test_radius_lowering_is_summarised_for_the_build_output():
    assert smoothing_radius_summary({"radius_reduced_disks": 0}).startswith("no disk")
    record = {"radius_reduced_disks": 30, "max_radius_reduction": 0.034}
    assert smoothing_radius_summary(record) == "30 disks, by up to 3.4 % (to keep the disks apart)"


def test_margin_check_is_summarised_for_the_build_output():
    kept = {"margin": 0.05, "pairs": 900, "short": 0, "smallest_ratio": 0.0652}
    assert smoothing_margin_summary(kept) == (
        "margin kept: nearby disks at least 5 % of their distance apart (closest 6.5 %)"
    )
    short = {"margin": 0.05, "pairs": 900, "short": 3, "smallest_ratio": 0.021}
    assert smoothing_margin_summary(short).startswith("3 nearby pairs closer than the 5 % margin (closest 2.1 %)")


def test_build_from_geosacs_npz(tmp_path):
    paths = []
    for k, demo in enumerate((human_demo(3), human_demo(4, lateral=0.03))):
        path = tmp_path / f"geosacs{k}.npz"
        np.savez(path, position=demo.positions, orientation=quaternions_xyzw_to_wxyz(demo.orientations))
        paths.append(str(path))
    assert main(["build", *paths, "-o", str(tmp_path / "c.npz")]) == 0
    canal = Canal.load(tmp_path / "c.npz")
    # The w-first file was converted: the tool points down (roll of pi) as in the demonstrations.
    assert abs(canal.orientations[0, 0]) > 0.99


def test_build_from_tlgc_mat(tmp_path):
    cells = np.empty((1, 2), dtype=object)
    cells[0, 0] = human_demo(5).positions
    cells[0, 1] = human_demo(6, lateral=0.02).positions
    path = tmp_path / "task.mat"
    scipy.io.savemat(path, {"smoothData": cells})
    assert main(["build", str(path), "-o", str(tmp_path / "c.npz")]) == 0
    assert Canal.load(tmp_path / "c.npz").provenance["sources"] == [f"{path}[0]", f"{path}[1]"]


def test_build_from_ros_bags(tmp_path):
    pytest.importorskip("rosbags")
    from test_formats_rosbag import POSE, write_bag

    ros1 = write_bag(tmp_path / "a.bag", 1, {"/lio_1c/pose": POSE})
    ros2 = write_bag(tmp_path / "b", 2, {"/lio_1c/pose": POSE})
    assert main(["build", str(ros1), str(ros2), "--topic", "/lio_1c/pose", "-o", str(tmp_path / "c.npz"), "--spacing", "0.01"]) == 0
    assert Canal.load(tmp_path / "c.npz").n_disks > 5


def test_user_mistakes_print_one_line_and_exit_non_zero(tmp_path, csv_demos):
    missing = run("build", str(tmp_path / "missing.csv"), str(csv_demos[0]), "-o", str(tmp_path / "x.npz"))
    assert missing.returncode == 1
    assert "missing.csv" in missing.stderr and "Traceback" not in missing.stderr
    assert len(missing.stderr.strip().splitlines()) == 1

    single = run("build", str(csv_demos[0]), "-o", str(tmp_path / "x.npz"))
    assert single.returncode == 1 and "at least 2" in single.stderr and "Traceback" not in single.stderr

    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, something=np.zeros(3))
    info = run("info", str(foreign))
    assert info.returncode == 1 and "not a canalsa canal" in info.stderr

    usage = run("build")
    assert usage.returncode == 2 and "Traceback" not in usage.stderr


def test_help_lists_commands():
    result = run("--help")
    assert result.returncode == 0
    for command in ("build", "info", "plot", "demo"):
        assert command in result.stdout


def test_build_over_one_of_its_inputs_is_refused_in_a_real_process(tmp_path, csv_demos):
    """``canalsa build A.csv B.csv -o A.csv`` once replaced the demonstration with the canal."""
    before = csv_demos[0].read_bytes()
    for output in (csv_demos[0], tmp_path / "demo1.npz"):
        if output.suffix == ".npz":
            save_demonstration(human_demo(1, 500), output)
            before = output.read_bytes()
        result = run("build", str(output), str(csv_demos[1]), "-o", str(output), "--force")
        assert result.returncode == 1 and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
        assert output.read_bytes() == before


def test_version_prints_the_installed_version():
    from canalsa._version import __version__

    result = run("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"canalsa {__version__}"


def test_version_is_the_same_with_and_without_the_fast_path(capsys):
    """``python -m canalsa --version`` answers before importing typer; ``main`` says the same."""
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == run("--version").stdout
    code = "import sys; sys.argv = ['canalsa', '--version']\n"
    code += "from canalsa.__main__ import console_main\nconsole_main(); print(sorted(m for m in ('typer', 'rich') if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip().splitlines()[-1] == "[]"


def test_build_says_which_radii_smoothing_lowered_and_that_the_margin_holds(tlgc_dir, tmp_path, capsys):
    """Pick and place (TLGC, real demonstrations) is the canal whose margin costs some radius."""
    import re

    assert main(["build", str(tlgc_dir / "pick_place.mat"), "-o", str(tmp_path / "pp.npz")]) == 0
    out = " ".join(capsys.readouterr().out.split())
    lowered = re.search(r"radius lowered (\d+) disks, by up to (\d+\.\d) % \(to keep the disks apart\)", out)
    assert lowered and int(lowered.group(1)) > 0 and 0.0 < float(lowered.group(2)) < 10.0, out
    assert re.search(r"disks apart margin kept: nearby disks at least 5 % of their distance apart \(closest \d", out)
    record = Canal.load(tmp_path / "pp.npz").provenance["smoothing"]
    assert record["radius_reduced_disks"] == int(lowered.group(1)) and record["margin"]["short"] == 0
