"""Canals that learn from corrections: ``canalsa refine`` and the pure refinement behind it.

The runs are real: the shared controller under the run loop with a perfectly tracking robot,
driven by a scripted user who pushes the stick at given places, so the session logs hold the
commanded trajectory exactly as a run writes it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa import Demonstration, SharedController, ViewFrame, build_canal, mapping_from_name
from canalsa.cli import main
from canalsa.control import ControllerConfig, Intent, SessionLog
from canalsa.control.executed_paths import executed_paths
from canalsa.core.canal import Canal
from canalsa.core.refine import ExecutedPath, refine_canal
from canalsa.errors import FormatError
from canalsa.runner import RunConfig, Runner

from conftest import arch_points
from test_faults import FakeRobot

S_CORRECTED = 0.5  # where the scripted users correct, m along the canal
FAR = 0.25  # farther than this from the correction is "the rest", m (window 0.1 + radius smoothing)


def two_demonstrations_canal() -> Canal:
    """A canal of two demonstrations 2 cm apart across an arch (unsmoothed: exact comparisons)."""
    arch = arch_points(300)
    demos = [Demonstration(arch + [dx, 0.0, 0.0], source=f"demo{k}") for k, dx in enumerate((-0.01, 0.01))]
    return build_canal(demos)


CANAL = two_demonstrations_canal()


class ScriptedUser:
    """Starts; pushes the stick at given arc lengths; reverses at the far end; stops when told.

    Parameters
    ----------
    pushes : list of (direction, s, stick, seconds)
        On the trip in ``direction``, once the target passes ``s``: hold ``stick`` for ``seconds``.
    back : bool
        Reverse at the far end and come back to the start.
    stop_at : float, optional
        Press stop once the target passes this arc length (a run ended midway).
    """

    def __init__(self, pushes=(), back=False, stop_at=None):
        self.pushes = [list(p) + [None] for p in pushes]  # + the time the push began
        self.back, self.stop_at = back, stop_at
        self.command = None
        self.started = self.reversed = False

    @property
    def finished(self) -> bool:
        """Every push done and at the end of the last trip (or stopped)."""
        c = self.command
        if c is None:
            return False
        if c.state == "stopped":
            return True
        pushes_done = all(p[4] == "done" for p in self.pushes)
        return pushes_done and c.state == "at_end" and (c.direction < 0) == self.back

    def observe(self, command):
        self.command = command

    def poll(self, now):
        c = self.command
        if not self.started:
            self.started = True
            return Intent(start=True)
        if self.stop_at is not None and c.s >= self.stop_at:
            return Intent(stop=True)
        for push in self.pushes:
            direction, s, stick, seconds, begun = push
            passed = c.s >= s - 1e-9 if direction > 0 else c.s <= s + 1e-9
            if direction == c.direction and passed and begun is None:
                push[4] = now
                begun = now
            if isinstance(begun, float):
                if now - begun < seconds:
                    return Intent(stick=stick)
                push[4] = "done"
                return Intent()
        if self.back and not self.reversed and c.state == "at_end" and c.direction > 0:
            if all(p[4] == "done" for p in self.pushes if p[0] > 0):
                self.reversed = True
                return Intent(reverse=True)
        return Intent()


def drive(user: ScriptedUser, canal: Canal = CANAL, seconds: float = 120.0) -> SessionLog:
    """Run ``canal`` with ``user`` (fixed mapping, front view, 100 Hz) and return the session log."""
    controller = SharedController(canal, mapping_from_name("fixed"), ViewFrame.front(), ControllerConfig())
    robot = FakeRobot(canal.centers[0], canal.orientations[0])
    runner = Runner(controller, robot, user, config=RunConfig(realtime=False), clock=lambda: 0.0)
    runner.run(duration=seconds, until=lambda: user.finished)
    return controller.log


def trips_of(*logs: SessionLog, canal: Canal = CANAL) -> list[ExecutedPath]:
    return [p for k, log in enumerate(logs) for p in executed_paths(log, canal, f"run{k}").paths]


def corrected_point(log: SessionLog, canal: Canal = CANAL) -> np.ndarray:
    """Where the (first) correction of a run left the target, m."""
    c = log.of_kind("correction")[0]
    return canal.point(c["s"], c["rho_end"], c["phi_end"])


def distance_to_line(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance (P,) of each point (P, 3) from the polyline ``line`` (L, 3), m."""
    a, b = line[:-1], line[1:]
    ab = b - a
    u = np.clip(np.einsum("pld,ld->pl", points[:, None] - a[None], ab) / np.einsum("ld,ld->l", ab, ab), 0.0, 1.0)
    nearest = a[None] + u[..., None] * ab[None]
    return np.linalg.norm(points[:, None] - nearest, axis=2).min(axis=1)


def rest_mask(canal: Canal = CANAL, around: float = S_CORRECTED) -> np.ndarray:
    return np.abs(canal.s - around) > FAR


PUSH_RIGHT = [(1, S_CORRECTED, (1.0, 0.0), 0.3)]  # ~1 cm to the user's right
PUSH_LEFT = [(1, S_CORRECTED, (-1.0, 0.0), 0.3)]


@pytest.fixture(scope="module")
def right_logs():
    return [drive(ScriptedUser(PUSH_RIGHT)) for _ in range(3)]


def test_consistent_corrections_move_the_centre_towards_them_and_leave_the_rest_within_a_millimetre(right_logs):
    result = refine_canal(CANAL, trips_of(*right_logs))
    new = result.canal
    i = CANAL.index_at(S_CORRECTED)
    wanted = corrected_point(right_logs[0]) - CANAL.centers[i]
    moved = new.centers[i] - CANAL.centers[i]
    # Three trips and two stored demonstrations: 3/5 of the way to the corrected point.
    assert moved @ wanted / (wanted @ wanted) == pytest.approx(0.6, abs=0.05)
    assert np.linalg.norm(np.cross(moved, wanted)) < 0.1 * np.linalg.norm(wanted) ** 2
    rest = rest_mask()
    assert distance_to_line(new.centers[rest], CANAL.centers).max() < 0.001
    assert np.abs(new.radii[rest] - CANAL.radii[rest]).max() < 0.001
    assert result.largest_shift[1] == pytest.approx(S_CORRECTED, abs=0.03)
    # The radius adapts: the stored demonstrations are now off-centre on one side.
    assert new.radii[i] > CANAL.radii[i]
    assert new.demonstrations.shape == (5, CANAL.n_disks, 3)


def test_refining_again_with_the_same_runs_moves_the_centre_further(right_logs):
    once = refine_canal(CANAL, trips_of(*right_logs)).canal
    # The refined canal is another canal: its runs would log its digest. Reuse the trips as data.
    twice = refine_canal(once, trips_of(*right_logs)).canal
    i = CANAL.index_at(S_CORRECTED)
    assert np.linalg.norm(twice.centers[i] - CANAL.centers[i]) > np.linalg.norm(once.centers[i] - CANAL.centers[i])
    assert twice.provenance["refined"]["times"] == 2


def test_opposite_corrections_cancel(right_logs):
    left = drive(ScriptedUser(PUSH_LEFT))
    new = refine_canal(CANAL, trips_of(right_logs[0], left)).canal
    assert np.linalg.norm(new.centers - CANAL.centers, axis=1).max() < 0.001


def test_a_correction_undone_in_the_same_run_cancels():
    undo = drive(ScriptedUser([*PUSH_RIGHT, (1, S_CORRECTED + 0.01, (-1.0, 0.0), 0.3)]))
    assert len(undo.of_kind("correction")) == 2
    new = refine_canal(CANAL, trips_of(undo)).canal
    assert np.linalg.norm(new.centers - CANAL.centers, axis=1).max() < 0.001


def test_a_run_that_left_the_canal_widens_it_only_locally():
    out = drive(ScriptedUser([(1, S_CORRECTED, (1.0, 0.0), 1.5)]))  # 5 cm of push: out by the overshoot
    assert out.of_kind("excursion_start")
    farthest = corrected_point(out)
    new = refine_canal(CANAL, trips_of(out)).canal
    i = CANAL.index_at(S_CORRECTED)
    assert np.linalg.norm(farthest - CANAL.centers[i]) > CANAL.radii[i]  # it was outside
    assert np.linalg.norm(farthest - new.centers[i]) <= new.radii[i] + 1e-9  # now it is inside
    # ... with the canal's margin (5 % of its radius), and no more room than that.
    assert new.radii[i] <= np.linalg.norm(farthest - new.centers[i]) + 0.1 * CANAL.radii[i]
    rest = rest_mask()
    assert np.abs(new.radii[rest] - CANAL.radii[rest]).max() < 0.001
    assert distance_to_line(new.centers[rest], CANAL.centers).max() < 0.001


def test_a_reach_across_the_canal_that_never_left_it_does_not_widen_it():
    # The ratio rule carries the target to one side (0.2 m); the user then reaches across to the
    # other side (0.6 m): a change of offset of 1.6 radii, though the target stays inside the canal.
    # Two mirrored runs: the changes cancel, the centre stays; nothing needed more room.
    across = [drive(ScriptedUser([(1, 0.2, (k, 0.0), 0.25), (1, 0.6, (-k, 0.0), 0.5)])) for k in (1.0, -1.0)]
    for log in across:
        reach = log.of_kind("correction")[1]
        assert reach["rho_end"] < 1.0 and abs(np.cos(reach["phi_end"]) - np.cos(reach["phi_start"])) > 1.9
    result = refine_canal(CANAL, trips_of(*across))
    assert result.shift.max() < 1e-6
    assert np.abs(result.radius_change).max() < 1e-9


def test_where_no_run_left_the_canal_the_radius_grows_no_more_than_the_centre_moved(right_logs):
    assert all(c["rho_end"] < 1.0 for log in right_logs for c in log.of_kind("correction"))
    result = refine_canal(CANAL, trips_of(*right_logs))
    # Only the stored demonstrations need more room: at most the shift farther away, anywhere
    # within the radius envelope's width (it smooths the radius without lowering it).
    near = np.abs(CANAL.s[:, None] - CANAL.s[None, :]) <= CANAL.config.radius_smoothing + 1e-9
    nearby_shift = np.where(near, result.shift[None, :], 0.0).max(axis=1)
    assert result.radius_change.max() > 0.0
    assert (result.radius_change <= nearby_shift + 1e-6).all()


def test_trips_both_ways_count_and_a_run_stopped_midway_is_left_out():
    there_and_back = drive(ScriptedUser([*PUSH_RIGHT, (-1, S_CORRECTED, (1.0, 0.0), 0.3)], back=True))
    reading = executed_paths(there_and_back, CANAL, "both")
    assert [p.direction for p in reading.paths] == [1, -1]
    assert not reading.partial
    stopped = executed_paths(drive(ScriptedUser(PUSH_RIGHT, stop_at=0.7)), CANAL, "stopped")
    assert stopped.paths == [] and len(stopped.partial) == 1 and "start to far end" in stopped.partial[0]
    # The way back's correction moved the canal as the way out's did (the same stick, the same view).
    new = refine_canal(CANAL, reading.paths).canal
    i = CANAL.index_at(S_CORRECTED)
    back_only = refine_canal(CANAL, reading.paths[1:]).canal
    assert np.linalg.norm(back_only.centers[i] - CANAL.centers[i]) > 0.002
    assert np.linalg.norm(new.centers[i] - CANAL.centers[i]) > 0.002


@settings(max_examples=25, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0.0, 1.0), st.floats(-1.2, 1.2), st.floats(-1.2, 1.2)), min_size=1, max_size=6
    ),
    st.floats(0.02, 0.3),
)
def test_refined_canals_are_valid(corrections, window):
    trips = []
    for where, qx, qy in corrections:  # one trip per correction, anywhere, up to 1.2 radii (out of the canal)
        s_c = where * CANAL.length
        s = np.array([0.0, s_c, s_c, CANAL.length])
        q = np.array([[0.0, 0.0], [0.0, 0.0], [qx, qy], [qx, qy]])
        trips.append(ExecutedPath("hypothesis", s, q, np.array([False, True, True, False]), 1))
    new = refine_canal(CANAL, trips, window=window).canal
    for name in ("tangents", "x_axes", "y_axes"):
        assert np.allclose(np.linalg.norm(getattr(new, name), axis=1), 1.0, atol=1e-6)
    assert np.allclose(np.einsum("ij,ij->i", new.tangents, new.x_axes), 0.0, atol=1e-6)
    assert np.allclose(np.einsum("ij,ij->i", new.x_axes, new.y_axes), 0.0, atol=1e-6)
    assert (new.radii > 0).all() and (np.diff(new.s) > 0).all()
    assert new.n_disks == CANAL.n_disks


# ------------------------------------------------------------------------------ the command line
def write(log: SessionLog, path) -> str:
    log.write_jsonl(path)
    return str(path)


@pytest.fixture
def files(tmp_path, right_logs):
    canal = tmp_path / "canal.npz"
    CANAL.save(canal)
    logs = [write(log, tmp_path / f"run{k}.jsonl") for k, log in enumerate(right_logs)]
    return canal, logs


def test_cli_refines_and_says_what_it_used(tmp_path, files, capsys):
    canal, logs = files
    out = tmp_path / "refined.npz"
    assert main(["refine", str(canal), *logs, "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "used 3 complete trips from 3 logs" in printed
    assert "largest centre shift" in printed and "at s = 0.5" in printed and "radius change" in printed
    refined = Canal.load(out)
    assert refined.demonstrations.shape[0] == 5
    assert main(["refine", str(canal), *logs, "-o", str(out)]) == 1  # exists: refused without --force
    assert "--force" in capsys.readouterr().err
    assert main(["refine", str(canal), *logs, "-o", str(out), "--force"]) == 0


def refused(capsys, tmp_path, args) -> str:
    out = tmp_path / "new.npz"
    assert main(["refine", *args, "-o", str(out)]) == 1
    assert not out.exists()
    return capsys.readouterr().err


def test_cli_refuses_an_old_log_without_trajectory_records(tmp_path, files, capsys):
    canal, logs = files
    old = tmp_path / "old.jsonl"
    lines = [line for line in open(logs[0]) if '"event": "path"' not in line]
    header = json.loads(lines[0])
    header.pop("trajectory")
    old.write_text(json.dumps(header) + "\n" + "".join(lines[1:]))
    message = refused(capsys, tmp_path, [str(canal), str(old)])
    assert "old.jsonl" in message and "Run the task again with this canalsa" in message


def test_cli_refuses_a_log_of_another_canal(tmp_path, files, capsys):
    canal, logs = files
    other = tmp_path / "other.npz"
    refine_canal(CANAL, trips_of(SessionLog.read_jsonl(logs[0]))).canal.save(other)
    assert "another canal" in refused(capsys, tmp_path, [str(other), logs[0]])


@pytest.mark.parametrize(
    "damage, expected",
    [
        (lambda lines: lines[:-1], "truncated"),
        (lambda lines: [line.replace('"rho": ', '"rho": NaN, "x": ', 1) if '"path"' in line else line for line in lines], "NaN"),
        (lambda lines: [line.replace('"s": ', '"z": ', 1) if '"path"' in line else line for line in lines], "incomplete"),
        (lambda lines: lines[:3] + ["{not json\n"] + lines[3:], "not JSON"),
    ],
    ids=["truncated", "nan", "missing-field", "garbage"],
)
def test_cli_refuses_a_damaged_log_and_writes_nothing(tmp_path, files, capsys, damage, expected):
    canal, logs = files
    bad = tmp_path / "bad.jsonl"
    bad.write_text("".join(damage(open(logs[0]).readlines())))
    assert expected in refused(capsys, tmp_path, [str(canal), logs[1], str(bad)])


def test_cli_never_writes_onto_an_input(tmp_path, files, capsys):
    canal, logs = files
    before = canal.read_bytes()
    assert main(["refine", str(canal), *logs, "-o", str(canal), "--force"]) == 1
    assert "input" in capsys.readouterr().err
    assert canal.read_bytes() == before


def test_cli_refuses_logs_without_a_complete_trip(tmp_path, files, capsys):
    canal, _ = files
    stopped = write(drive(ScriptedUser(PUSH_RIGHT, stop_at=0.7)), tmp_path / "stopped.jsonl")
    message = refused(capsys, tmp_path, [str(canal), stopped])
    assert "no complete trip" in message and "start to far end" in message


def test_a_canal_without_stored_demonstrations_cannot_be_refined(tmp_path):
    from canalsa.core.build import canal_from_directrix
    from canalsa.errors import CanalFileError

    bare = canal_from_directrix(arch_points(), 0.03)
    trip = ExecutedPath("x", np.array([0.0, bare.length]), np.zeros((2, 2)), np.zeros(2, dtype=bool), 1)
    with pytest.raises(CanalFileError, match="no demonstrations"):
        refine_canal(bare, [trip])


def test_a_log_of_another_canal_is_refused_in_code_too(right_logs):
    arch = arch_points(300)
    other = build_canal([Demonstration(arch + [dx, 0.0, 0.0]) for dx in (-0.012, 0.012)])
    with pytest.raises(FormatError, match="another canal"):
        executed_paths(right_logs[0], other, "run0")


def test_plot_compare_draws_both_canals_and_the_change(tmp_path, files, capsys):
    from canalsa.plotting import canal_change

    canal, logs = files
    new = tmp_path / "refined.npz"
    assert main(["refine", str(canal), *logs, "-o", str(new)]) == 0
    image = tmp_path / "change.png"
    assert main(["plot", "--compare", str(canal), str(new), "-o", str(image)]) == 0
    assert image.stat().st_size > 10_000
    _, shift, radius_change = canal_change(CANAL, Canal.load(new))
    assert shift.argmax() == pytest.approx(CANAL.index_at(S_CORRECTED), abs=6) and radius_change.max() > 0
    assert canal_change(CANAL, CANAL)[1].max() == 0.0
    capsys.readouterr()
    assert main(["plot", "--compare", str(canal), "-o", str(image)]) == 1
    assert "--compare OLD NEW" in capsys.readouterr().err


def test_cli_runs_without_corrections_leave_the_canal_as_it_was(tmp_path, capsys):
    canal = tmp_path / "canal.npz"
    CANAL.save(canal)
    log = write(drive(ScriptedUser(back=True)), tmp_path / "plain.jsonl")
    out = tmp_path / "same.npz"
    assert main(["refine", str(canal), log, "-o", str(out)]) == 0
    printed = capsys.readouterr().out.replace("\n", " ")
    assert "used 2 complete trips" in printed and "no centre moved" in printed
    refined = Canal.load(out)
    assert np.array_equal(refined.centers, CANAL.centers) and np.array_equal(refined.radii, CANAL.radii)
