"""Drive the shared-autonomy controller from Python: no robot, no device, one tick at a time.

The controller is pure: you pass the time step ``dt`` and the user's :class:`~canalsa.Intent`, it
returns a :class:`~canalsa.Command` (pose, gripper, state, canal coordinates). Here a scripted
user presses start, lets the robot advance, pushes the stick right for half a second (a correction on
the current disk), lets go (the robot resumes from the new point, keeping its place in the
canal: the ratio rule) and stops::

    python examples/drive_the_controller.py
"""

from __future__ import annotations

from canalsa import Intent, SharedController, ViewFrame, build_canal, bundled_demonstrations, mapping_from_name

RATE = 100.0  # ticks per second; the controller works at any rate


def user(t: float) -> Intent:
    """What the scripted user does at time ``t`` (seconds)."""
    if t < 1.0 / RATE:
        return Intent(start=True)
    if 2.0 <= t < 2.5:
        return Intent(stick=(0.5, 0.0))  # half stick right
    if t >= 5.0:
        return Intent(stop=True)
    return Intent()


def main() -> None:
    canal = build_canal(bundled_demonstrations("painting"))
    controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
    dt = 1.0 / RATE
    for tick in range(int(5.5 * RATE)):
        t = tick * dt
        command = controller.tick(dt, user(t))
        if tick % int(RATE / 2) == 0:
            print(f"t = {t:4.1f} s  {command.state.value:10s}  s = {command.s:.3f} m  rho = {command.rho:.2f}"
                  f"  mapping case: {command.mapping_case}")
    print(f"final state: {command.state.value}")


if __name__ == "__main__":
    main()
