"""Build a canal from two demonstrations, smooth it, save it, load it back and look inside.

Run it with the bundled relocation demonstrations, or give your own files::

    python examples/build_and_inspect_canal.py
    python examples/build_and_inspect_canal.py demo1.csv demo2.csv --out my_canal.npz
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from canalsa import Canal, CanalConfig, build_canal, bundled_demonstrations, load_demonstrations, smooth_canal


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("demos", nargs="*", type=Path, help="two or more demonstration files (default: bundled)")
    parser.add_argument("--out", type=Path, help="where to save the canal (default: a temporary folder)")
    args = parser.parse_args(argv)

    demos = load_demonstrations(args.demos) if args.demos else bundled_demonstrations("relocation")
    canal = build_canal(demos, CanalConfig(spacing=0.01))          # one disk every 1 cm
    smoothed = smooth_canal(canal)                                  # ends snapped, no crossing disks
    print(f"{canal.n_disks} disks over {canal.length:.3f} m; radius {canal.radii.min() * 1000:.0f}"
          f"-{canal.radii.max() * 1000:.0f} mm; ends: {', '.join(smoothed.end_kinds)}")

    # A point in canal coordinates (s, rho, phi) and back: half way, 60 % out, towards +x_s.
    s = 0.5 * smoothed.canal.length
    point = smoothed.canal.point(s, rho=0.6, phi=0.0)
    rho, phi = smoothed.canal.coordinates(point, s)
    print(f"at s = {s:.3f} m: point {np.round(point, 3)} has rho = {rho:.2f}, phi = {phi:.2f} rad")

    with tempfile.TemporaryDirectory() as folder:
        path = smoothed.canal.save(args.out or Path(folder) / "canal.npz")
        loaded = Canal.load(path)
        same = np.array_equal(loaded.centers, smoothed.canal.centers)
        print(f"saved and loaded {path.name}: same directrix = {same}; built with {loaded.config}")


if __name__ == "__main__":
    main()
