"""Nothing the user made is lost: atomic writes, full and read-only disks, run folders, refusals.

Full and read-only folders are simulated two ways: a file in place of the folder (everywhere),
and a small tmpfs mounted for the test (needs root; skipped, with the reason, where mounting is
not permitted).
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from canalsa import Canal, SessionLog, save_demonstration
from canalsa import canal_from_directrix
from canalsa.cli import main
from canalsa.errors import OutputError
from canalsa.files import (
    atomic_open,
    check_new_output,
    check_writable_folder,
    fresh_folder,
    new_run_folder,
    write_text,
)
from canalsa.formats import load_demonstrations
from conftest import arch_points
from test_build import human_demo


# --- small disks ---------------------------------------------------------------------------------


def _mount_tmpfs(folder: Path, size: str) -> None:
    folder.mkdir()
    try:
        result = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
                                capture_output=True, text=True, timeout=30)  # fmt: skip
    except FileNotFoundError:
        pytest.skip("no 'mount' command: the full and read-only disk cases need it (and root)")
    if result.returncode != 0:
        pytest.skip(f"mounting a tmpfs is not permitted here ({result.stderr.strip()}): "
                    "the full and read-only disk cases need root")  # fmt: skip


def _unmount(folder: Path) -> None:
    subprocess.run(["umount", str(folder)], check=True, timeout=30)


@pytest.fixture
def small_disk(tmp_path):
    """A 1 MiB tmpfs (room for a canal and a plot), unmounted after the test."""
    folder = tmp_path / "disk"
    _mount_tmpfs(folder, "1m")
    yield folder
    _unmount(folder)


@pytest.fixture
def tiny_disk(tmp_path):
    """A 64 KiB tmpfs, unmounted after the test."""
    folder = tmp_path / "tiny"
    _mount_tmpfs(folder, "64k")
    yield folder
    _unmount(folder)


def fill(disk: Path) -> None:
    """Fill ``disk`` up to the last byte."""
    fd = os.open(disk / "filler", os.O_WRONLY | os.O_CREAT | os.O_APPEND)
    try:
        for size in (65536, 4096, 512, 1):
            while True:
                try:
                    os.write(fd, b"\0" * size)
                except OSError:
                    break
    finally:
        os.close(fd)
    assert os.statvfs(disk).f_bavail == 0


def make_read_only(disk: Path) -> None:
    subprocess.run(["mount", "-o", "remount,ro", str(disk)], check=True, timeout=30)


def leftovers(folder: Path) -> list[str]:
    """Temporary files an interrupted write left behind."""
    return [p.name for p in folder.rglob("*") if p.name.endswith(".tmp") or "probe" in p.name]


# --- every writer, on a full disk ----------------------------------------------------------------


def _canal(radius: float) -> Canal:
    return canal_from_directrix(arch_points(60), radius)


def _write_canal(path: Path, version: int) -> Path:
    return _canal(0.02 + 0.01 * version).save(path / "canal.npz")


def _write_log(path: Path, version: int) -> Path:
    log = SessionLog({"participant": f"P0{version}"})
    log.record("start", 0.0)
    log.write_jsonl(path / "session.jsonl")
    return path / "session.jsonl"


def _write_demo(suffix: str):
    def write(path: Path, version: int) -> Path:
        save_demonstration(human_demo(version, 200), path / f"demo{suffix}")
        return path / f"demo{suffix}"

    return write


def _write_plot(path: Path, version: int) -> Path:
    from canalsa.plotting import plot_canal

    return plot_canal(_canal(0.02), path / "canal.png", disks=2 + version)


def _write_results(path: Path, version: int) -> Path:
    from canalsa.study.results import StudyRow, write_results

    rows = [StudyRow("P01", "dynamic", "relocation", {"completion_time": 10.0 * version})]
    return write_results(rows, path / "results.csv", ["completion_time"])


def _write_painting(path: Path, version: int) -> Path:
    from canalsa.tasks.painting import SHEET, PaintCanvas

    canvas = PaintCanvas(SHEET, [(1.0, 0.0, 0.0)], width_pixels=64 * version)
    return canvas.save_png(path / "painting.png")


def _write_cheat_sheet(path: Path, version: int) -> Path:
    from canalsa.devices import load_profile, render_cheat_sheet

    return render_cheat_sheet(load_profile(("xbox", "dualsense")[version - 1]), path / "controls.png")


def _write_summary(path: Path, version: int) -> Path:
    return write_text(path / "summary.json", json.dumps({"version": version}))


WRITERS = {
    "canal": _write_canal,
    "session log": _write_log,
    "summary": _write_summary,
    "demonstration csv": _write_demo(".csv"),
    "demonstration npz": _write_demo(".npz"),
    "plot": _write_plot,
    "results csv": _write_results,
    "painting png": _write_painting,
    "cheat sheet": _write_cheat_sheet,
}


@pytest.mark.parametrize("kind", WRITERS)
def test_a_full_disk_leaves_the_previous_file_intact_and_says_so(small_disk, kind):
    write = WRITERS[kind]
    path = write(small_disk, 1)
    before = path.read_bytes()
    fill(small_disk)
    with pytest.raises(OutputError) as raised:
        write(small_disk, 2)
    message = str(raised.value)
    assert message.startswith(str(path)) and "disk full" in message and "previous file is unchanged" in message
    assert "\n" not in message
    assert path.read_bytes() == before
    assert leftovers(small_disk) == []


@pytest.mark.parametrize("kind", WRITERS)
def test_a_file_in_place_of_the_folder_fails_in_one_line(tmp_path, kind):
    (tmp_path / "blocker").write_text("a file, not a folder")
    with pytest.raises(OutputError, match="blocker: is a file, not a folder"):
        WRITERS[kind](tmp_path / "blocker", 1)
    assert (tmp_path / "blocker").read_text() == "a file, not a folder"


def test_a_read_only_disk_fails_in_one_line_and_keeps_the_file(small_disk):
    path = _write_canal(small_disk, 1)
    before = path.read_bytes()
    make_read_only(small_disk)
    with pytest.raises(OutputError, match=r"canal.npz: cannot write \(read-only file system\); the previous file"):
        _write_canal(small_disk, 2)
    assert path.read_bytes() == before


def test_an_error_while_writing_leaves_the_old_file_and_no_temporary(tmp_path):
    path = write_text(tmp_path / "notes.txt", "first")
    with pytest.raises(RuntimeError):
        with atomic_open(path, "w") as handle:
            handle.write("half of the second")
            raise RuntimeError("the writer failed")
    assert path.read_text() == "first" and leftovers(tmp_path) == []


# --- the writable check and run folders ---------------------------------------------------------


def test_the_writable_check_refuses_full_read_only_and_misplaced_folders(tmp_path, tiny_disk):
    assert check_writable_folder(tmp_path / "new" / "out").is_dir()
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="file: is a file, not a folder"):
        check_writable_folder(tmp_path / "file")
    with pytest.raises(OutputError, match="a file is in the way"):
        check_writable_folder(tmp_path / "file" / "out")
    fill(tiny_disk)
    with pytest.raises(OutputError, match=r"not writable \(disk full\)"):
        check_writable_folder(tiny_disk)
    (tiny_disk / "filler").unlink()
    make_read_only(tiny_disk)
    with pytest.raises(OutputError, match=r"read-only file system"):
        check_writable_folder(tiny_disk / "runs")
    assert leftovers(tmp_path) == []


def test_run_folders_are_never_reused(tmp_path):
    import datetime

    now = datetime.datetime(2026, 12, 17, 10, 31, 2)
    first = new_run_folder(tmp_path, "relocation", now=now)
    second = new_run_folder(tmp_path, "relocation", now=now)
    assert first.name == "2026-12-17T10-31-02_relocation" and second.name == "2026-12-17T10-31-02_relocation-2"
    study = [new_run_folder(tmp_path, "x", layout=("P01", "dynamic", "painting")) for _ in range(2)]
    assert [p.relative_to(tmp_path).as_posix() for p in study] == ["P01/dynamic/painting", "P01/dynamic/painting-2"]
    (tmp_path / "eval").mkdir()
    assert fresh_folder(tmp_path / "eval") == tmp_path / "eval"  # empty: used
    (tmp_path / "eval" / "report.md").write_text("earlier study")
    assert fresh_folder(tmp_path / "eval") == tmp_path / "eval-2"


def test_an_output_that_is_an_input_is_refused_even_with_force(tmp_path):
    source = tmp_path / "demo.csv"
    source.write_text("x,y,z\n")
    (tmp_path / "link.csv").symlink_to(source)
    for output in (source, tmp_path / "." / "demo.csv", tmp_path / "link.csv"):
        with pytest.raises(OutputError, match="the output is the input file"):
            check_new_output(output, force=True, inputs=[source])
    with pytest.raises(OutputError, match="exists already.*--force"):
        check_new_output(source, inputs=[])
    assert check_new_output(source, force=True) == source


# --- the command line ----------------------------------------------------------------------------


def one_error_line(capsys) -> str:
    """The single line a user mistake prints (and no traceback)."""
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.fixture
def demos(tmp_path):
    paths = [tmp_path / "A.csv", tmp_path / "B.csv"]
    save_demonstration(human_demo(1, 300), paths[0])
    save_demonstration(human_demo(2, 280, lateral=0.03), paths[1])
    return paths


def test_build_refuses_to_replace_an_input_or_an_existing_canal(tmp_path, demos, capsys):
    a, b = map(str, demos)
    original = demos[0].read_bytes()
    assert main(["build", a, b, "-o", a]) == 1
    assert "A.csv" in one_error_line(capsys) and demos[0].read_bytes() == original
    canal = tmp_path / "canal.npz"
    assert main(["build", a, b, "-o", str(canal), "--spacing", "0.02"]) == 0
    capsys.readouterr()
    built = canal.read_bytes()
    assert main(["build", str(canal), b, "-o", str(canal), "--force"]) == 1  # an .npz input, even with --force
    assert "the output is the input file" in one_error_line(capsys)
    assert main(["build", a, b, "-o", str(canal)]) == 1
    assert "exists already. Choose another name, or add --force" in one_error_line(capsys)
    assert canal.read_bytes() == built
    assert main(["build", a, b, "-o", str(canal), "--force", "--spacing", "0.01"]) == 0
    assert canal.read_bytes() != built


def test_build_output_mistakes_print_one_line(tmp_path, demos, capsys):
    a, b = map(str, demos)
    (tmp_path / "folder.npz").mkdir()
    for output, expected in (
        (tmp_path, "a canal is saved as .npz"),
        (tmp_path / "folder.npz", "folder.npz: is a folder"),
        (tmp_path / "A.csv" / "canal.npz", "A.csv is a file, not a folder"),
    ):
        assert main(["build", a, b, "-o", str(output)]) == 1
        assert expected in one_error_line(capsys)


def test_build_into_a_read_only_folder_prints_one_line(demos, small_disk, capsys):
    make_read_only(small_disk)
    assert main(["build", *map(str, demos), "-o", str(small_disk / "canal.npz")]) == 1
    assert "cannot write (read-only file system)" in one_error_line(capsys)


def test_canal_file_mistakes_print_one_line(tmp_path, demos, capsys):
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, canalsa_format=np.array("canalsa-canal"), data=np.array([{"x": 1}], dtype=object))
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, something=np.array([{"x": 1}], dtype=object))
    for path, expected in (
        (demos[0], "is not a canal (an .npz archive): it looks like a demonstration"),
        (tmp_path, "is a folder, not a canal file"),
        (foreign, "not a canalsa canal"),
        (pickled, "holds Python objects"),
    ):
        for command in (["info", str(path)], ["run", str(path), "--headless", "--duration", "1"]):
            assert main(command) == 1
            line = one_error_line(capsys)
            assert expected in line and "allow_pickle" not in line, line


def test_info_on_a_canal_with_odd_provenance_still_summarises_it(tmp_path, capsys):
    canal = _canal(0.03)
    odd = dataclasses.replace(canal, provenance={"sources": 3, "dtw_costs": ["x"], "disk_intersections": 7})
    path = odd.save(tmp_path / "odd.npz")
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "not in the layout" in out and "disks" in out


def test_plot_mistakes_print_one_line(tmp_path, capsys):
    path = _canal(0.03).save(tmp_path / "canal.npz")
    for arguments, expected in (
        (["--disks", "1000000"], "--disks: cannot draw 1000000 disks. Give 1 to 500"),
        (["--disks", "0"], "cannot draw 0 disks"),
        (["-o", str(tmp_path)], "is a folder"),
        (["-o", str(tmp_path / "canal.txt")], "cannot draw an image as '.txt'"),
    ):
        output = [] if "-o" in arguments else ["-o", str(tmp_path / "p.png")]
        assert main(["plot", str(path), *output, *arguments]) == 1
        assert expected in one_error_line(capsys)
    assert not (tmp_path / "p.png").exists()


def test_a_folder_given_as_a_profile_or_a_script_prints_one_line(tmp_path, capsys):
    assert main(["controls", "--profile", str(tmp_path), "-o", str(tmp_path / "c.png")]) == 1
    assert "is a folder, not a profile file" in one_error_line(capsys)
    assert main(["demo", "--headless", "--input", f"script:{tmp_path}", "--output", str(tmp_path / "out")]) == 1
    assert "is a folder, not an input script file" in one_error_line(capsys)
    assert main(["record", "-o", str(tmp_path / "d.csv"), "--input", f"script:{tmp_path}"]) == 1
    assert "is a folder, not an input script file" in one_error_line(capsys)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
    assert not list(tmp_path.glob("*.partial.csv"))


# --- runs ------------------------------------------------------------------------------------------


def _script(tmp_path: Path, seconds: float = 1.0) -> str:
    script = tmp_path / "script.jsonl"
    script.write_text(json.dumps({"t": 0.0, "press": ["start"]}) + "\n" + json.dumps({"t": seconds}) + "\n")
    return f"script:{script}"


def test_every_run_gets_its_own_folder_and_the_study_layout_import_log_reads(tmp_path, capsys):
    out = tmp_path / "out"
    script = _script(tmp_path)
    for _ in range(2):
        assert main(["demo", "--headless", "--input", script, "--output", str(out)]) == 0
    runs = sorted(p for p in out.iterdir())
    assert len(runs) == 2 and all(p.name.endswith("relocation") or p.name.endswith("relocation-2") for p in runs)
    assert all((p / "session.jsonl").is_file() and (p / "summary.json").is_file() for p in runs)
    assert f"output folder: {runs[0]}" in capsys.readouterr().out.replace("\n", "")
    study = tmp_path / "study"
    for participant in ("P01", "P02"):
        assert main(["demo", "--headless", "--input", script, "--output", str(study), "--participant", participant,
                     "--mapping", "fixed"]) == 0  # fmt: skip
    assert main(["demo", "--headless", "--input", script, "--output", str(study), "--participant", "P01",
                 "--mapping", "fixed"]) == 0  # fmt: skip: a repeat goes beside, never over
    assert (study / "P01" / "fixed" / "relocation-2" / "session.jsonl").is_file()
    (study / "P01" / "fixed" / "relocation-2" / "session.jsonl").unlink()  # the experimenter drops the repeat
    capsys.readouterr()
    assert main(["study", "import-log", str(study), "-o", str(tmp_path / "results.csv")]) == 0
    rows = (tmp_path / "results.csv").read_text().splitlines()
    assert rows[1].startswith("P01,fixed,relocation,") and rows[2].startswith("P02,fixed,relocation,")


@pytest.mark.parametrize("how", ["file in the way", "read-only", "full"])
def test_an_unwritable_out_fails_before_the_robot_moves(tmp_path, tiny_disk, capsys, monkeypatch, how):
    from canalsa.robots import factory

    made = []
    monkeypatch.setattr(factory, "make_robot", lambda *a, **k: made.append(1))  # the robot must not even start
    if how == "file in the way":
        out = tmp_path / "out"
        out.write_text("not a folder")
    else:
        out = tiny_disk / "out"
        out.mkdir()
        fill(tiny_disk) if how == "full" else make_read_only(tiny_disk)
    for command in (["demo"], ["run", str(_canal(0.03).save(tmp_path / "c.npz"))]):
        assert main([*command, "--headless", "--input", _script(tmp_path), "--output", str(out)]) == 1
        line = one_error_line(capsys)
        assert str(out) in line and ("file" in line if how == "file in the way" else how.split()[0] in line), line
    assert made == []


def test_eval_checks_its_folder_before_the_study(tmp_path, capsys, monkeypatch):
    from canalsa.evaluation import simulated_study

    monkeypatch.setattr(simulated_study, "run_study", lambda *a, **k: pytest.fail("the study ran"))
    (tmp_path / "out").write_text("not a folder")
    assert main(["eval", "--participants", "1", "--output", str(tmp_path / "out")]) == 1
    assert "is a file, not a folder" in one_error_line(capsys)


# --- recordings ------------------------------------------------------------------------------------


def _record_script(tmp_path: Path, stop_at: float | None) -> str:
    steps = [{"t": 0.1, "press": ["start"]}, {"t": 0.2, "stick": [0.5, 0.2]}]
    steps.append({"t": stop_at, "press": ["stop"]} if stop_at is not None else {"t": 30.0})
    path = tmp_path / "record.jsonl"
    path.write_text("".join(json.dumps(s) + "\n" for s in steps))
    return f"script:{path}"


def test_a_saved_recording_leaves_no_partial_file(tmp_path):
    output = tmp_path / "demo.csv"
    assert main(["record", "-o", str(output), "--robot", "sim", "--input", _record_script(tmp_path, 1.5)]) == 0
    assert load_demonstrations(output)[0].n_samples > 100
    assert not list(tmp_path.glob("*.partial*"))


def test_a_full_disk_while_recording_keeps_a_valid_partial_recording_and_says_where(tiny_disk, tmp_path, capsys):
    output = tiny_disk / "demo.npz"
    (tiny_disk / "earlier.partial.csv").write_text("someone's file")  # never touched
    assert main(["record", "-o", str(output), "--robot", "sim", "--input", _record_script(tmp_path, 20.0)]) == 1
    captured = capsys.readouterr()
    partial = tiny_disk / "demo.partial.csv"
    assert "warning:" in captured.out and "disk full" in captured.out.replace("\n", " ")
    line = captured.err.strip().splitlines()[-1]
    assert "disk full" in line and f"recorded samples are kept in {partial}" in line and "Traceback" not in captured.err
    (demo,) = load_demonstrations(partial)  # cut back to the last whole line: valid
    assert demo.n_samples > 50 and np.all(np.diff(demo.times) > 0)
    assert (tiny_disk / "earlier.partial.csv").read_text() == "someone's file"
    assert not output.exists() and leftovers(tiny_disk) == []


def test_an_interrupted_recording_keeps_its_samples(tmp_path, monkeypatch, capsys):
    from canalsa.recording import session

    original = session.Teleop.tick
    calls = []

    def tick(self, *args):
        calls.append(1)
        if len(calls) == 300:
            raise KeyboardInterrupt  # Ctrl-C in the middle of the recording
        return original(self, *args)

    monkeypatch.setattr(session.Teleop, "tick", tick)
    output = tmp_path / "demo.csv"
    assert main(["record", "-o", str(output), "--robot", "sim", "--input", _record_script(tmp_path, None)]) == 130
    err = capsys.readouterr().err
    partial = tmp_path / "demo.partial.csv"
    assert f"interrupted: " in err and f"kept in {partial}" in err and "Traceback" not in err
    (demo,) = load_demonstrations(partial)
    assert 250 < demo.n_samples < 300 and not output.exists()


@pytest.mark.parametrize("how", ["file in the way", "read-only", "full"])
def test_record_into_an_unwritable_folder_fails_before_anything_starts(tmp_path, tiny_disk, capsys, how):
    if how == "file in the way":
        (tmp_path / "blocker").write_text("not a folder")
        output = tmp_path / "blocker" / "demo.csv"
    else:
        output = tiny_disk / "demo.csv"
        fill(tiny_disk) if how == "full" else make_read_only(tiny_disk)
    script = _record_script(tmp_path, 1.0)
    assert main(["record", "-o", str(output), "--robot", "sim", "--input", script]) == 1
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    assert ("is a file, not a folder" if how == "file in the way" else how.split()[0]) in lines[0], lines[0]
    assert "simulator ready" not in captured.out  # the robot was never started
    if output.parent.is_dir():
        assert not list(output.parent.glob("*.partial*"))
