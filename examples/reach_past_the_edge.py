"""Reach past the canal's edge to grasp something outside it, then glide back into the canal.

A scripted user presses start, holds *reach* and pushes the stick right for 8 s (at half the
correction speed, up to 15 cm past the edge), closes the gripper there (reach still held, so
the robot holds its place), lets go of everything (the robot glides back into the canal over
the following disks) and stops. It prints how far outside the canal the target is, the log's
``reach_end`` event and the summary's count::

    python examples/reach_past_the_edge.py
"""

from __future__ import annotations

from canalsa import Intent, SharedController, ViewFrame, build_canal, bundled_demonstrations, mapping_from_name
from canalsa.study.session_measures import summarize_session

RATE = 100.0  # ticks per second


def user(t: float) -> Intent:
    """What the scripted user does at time ``t`` (seconds)."""
    if t < 1.0 / RATE:
        return Intent(start=True)
    if 1.0 <= t < 9.0:
        return Intent(stick=(1.0, 0.0), reach=True)  # push right, past the edge
    if 9.0 <= t < 9.0 + 1.0 / RATE:
        return Intent(gripper_toggle=True, reach=True)  # grasp out there
    if 9.0 <= t < 10.0:
        return Intent(reach=True)  # still holding reach: the robot stays
    if t >= 16.0:
        return Intent(stop=True)
    return Intent()  # let go: glide back into the canal


def main() -> None:
    canal = build_canal(bundled_demonstrations("relocation"))
    controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
    dt = 1.0 / RATE
    for tick in range(int(16.5 * RATE)):
        t = tick * dt
        command = controller.tick(dt, user(t))
        if tick % int(RATE) == 0:
            radius = canal.disk_at(command.s).radius
            outside = max(command.rho - 1.0, 0.0) * radius
            print(f"t = {t:4.1f} s  {command.state.value:10s}  reaching = {command.reaching!s:5s}  "
                  f"outside the canal by {100 * outside:4.1f} cm  s = {command.s:.3f} m")  # fmt: skip
    (reach,) = controller.log.of_kind("reach_end")
    print(f"reach: {reach['duration']:.1f} s, largest excess {100 * reach['largest_excess']:.1f} cm")
    summary = summarize_session(controller.log)
    print(f"reaches = {summary.reaches}, largest reach = {100 * summary.largest_reach:.1f} cm")
    print(f"final state: {command.state.value}, inside the canal = {not command.out_of_canal}")


if __name__ == "__main__":
    main()
