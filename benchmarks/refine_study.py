"""Do refined canals need fewer and shorter corrections? A paired simulated study.

For each task and each simulated participant (the simulated study's participants, adaptive user
model, the ``ours`` condition, the paper's seat and time limit):

1. the participant does the task on the original canal (the condition's smoothed canal); the
   session log is kept;
2. the canal is refined from that log (``canalsa refine``: every complete trip of the run);
3. the same participant does the same task again on the refined canal: the same start layout,
   the same motor noise, the same practice level (both runs are the first of a session), so the
   canal is the only difference.

With ``--pooled`` a second refined canal per task is made from *all* participants' logs and
every participant runs it too (one canal for everybody instead of one per person).

Prints a Markdown table (corrections per task run and total correction time: mean ± SD, N, the
paired difference and a Wilcoxon signed-rank test) and writes ``results.csv``, the logs and the
canals below ``--out``. Run (an episode takes 10 to 60 s of one core; ``docs/results/refine.md`` has the commands it used)::

    nice -n 10 python benchmarks/refine_study.py --tasks painting --participants 10 --pooled --out out/refine/painting
    python benchmarks/refine_study.py --report out/refine/*/results.csv

The simulated participants are the ``default`` population unless ``--population`` names
another preset; the settings and the population's knobs are printed and saved in
``user_model.json`` beside the results, so a number stays traceable when a preset changes.

``--trace FOLDER`` prints where the correction time went in the logs of an earlier run: per
canal, end of the canal and visit there, the corrections' time, where they began (where the
ratio rule had carried the target) and how far they moved it.

``--pooled-only`` adds the pooled canal to an earlier run (its original logs), in ``pooled.csv``.
``--canal FILE --seed 1`` runs a given canal (e.g. that pooled canal) against the original on other
participants and start layouts: does what one group taught help people it never saw?

Not a ``bench_*`` file: ``make bench`` does not run it. ``docs/results/refine.md`` has the result.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from canalsa.control import SessionLog
from canalsa.core.canal import Canal
from canalsa.control.executed_paths import executed_paths
from canalsa.core.refine import DEFAULT_WINDOW, refine_canal
from canalsa.evaluation import StudyConfig, condition_named, run_episode, study_design
from canalsa.users import PARAMETER_RANGES, POPULATIONS

FIELDS = ("task", "participant", "canal", "corrections", "correction_time", "completion_time", "completed",
          "success", "excursions", "centre_shift_mm", "trips")  # fmt: skip


def episode_specs(task: str, participants: int, seed: int, population: str = "default"):
    """The ``ours`` episodes of ``task``, each the first of its session (same practice in both runs)."""
    config = StudyConfig(tasks=(task,), participants=participants, seed=seed, population=population)
    return [dataclasses.replace(s, order=0, session_length=1) for s in study_design(config) if s.condition == "ours"]


def user_model_settings(args) -> dict:
    """What the simulated participants were: the study's settings and the population's knobs.

    Printed and saved as ``user_model.json`` beside ``results.csv``, so that a number can be traced
    to the user model that made it even after a preset (e.g. ``paper-geosacs-fit``) changes.
    """
    config = StudyConfig(tasks=tuple(args.tasks), participants=args.participants, seed=args.seed, population=args.population)
    population = POPULATIONS[args.population]
    return {"population": population.name, "knobs": population.knobs(), "user_model": config.user_model,
            "seed": config.seed, "participants": config.participants, "time_limit_s": config.time_limit,
            "control_rate_hz": config.control_rate, "seats": config.seats, "condition": "ours",
            "episode": "first of its session (order 0, session length 1)", "refine_window_m": args.window,
            "parameter_ranges": {name: list(bounds) for name, bounds in PARAMETER_RANGES.items()}}  # fmt: skip


def row(task, spec, canal_name, result, shift=0.0, trips=0) -> dict:
    m = result.measures
    return {"task": task, "participant": spec.participant_id, "canal": canal_name, "corrections": m.corrections,
            "correction_time": round(m.correction_time, 2), "completion_time": round(m.completion_time, 2),
            "completed": m.completed, "success": round(m.success, 3), "excursions": m.excursions,
            "centre_shift_mm": round(shift * 1000, 1), "trips": trips}  # fmt: skip


def refined_from(canal, logs, window):
    readings = [executed_paths(SessionLog.read_jsonl(log), canal, str(log)) for log in logs]
    return refine_canal(canal, [p for r in readings for p in r.paths], window=window)


def run_task(task, args, writer, rows):
    folder = args.out / task
    folder.mkdir(parents=True, exist_ok=True)
    original = condition_named("ours").canal(task)
    specs = episode_specs(task, args.participants, args.seed, args.population)
    logs = {}

    def record(entry):
        rows.append(entry)
        writer.writerow(entry)
        args.csv_file.flush()
        print(f"  {entry['task']} {entry['participant']} {entry['canal']}: {entry['corrections']} corrections, "
              f"{entry['correction_time']} s", file=sys.stderr, flush=True)  # fmt: skip

    given = None if args.canal is None else Canal.load(args.canal)
    for spec in specs:
        logs[spec.participant_id] = log = folder / f"{spec.participant_id}_original.jsonl"
        if args.pooled_only:
            continue
        if given is not None:  # a canal refined from other runs, on these participants and layouts
            record(row(task, spec, "original", run_episode(spec, session_log=str(log))))
            result = run_episode(spec, canal=given, session_log=str(folder / f"{spec.participant_id}_{args.canal.stem}.jsonl"))
            record(row(task, spec, args.canal.stem, result))
            continue
        record(row(task, spec, "original", run_episode(spec, session_log=str(log))))
        refined = refined_from(original, [log], args.window)
        refined.canal.save(folder / f"{spec.participant_id}_refined.npz")
        result = run_episode(spec, canal=refined.canal, session_log=str(folder / f"{spec.participant_id}_refined.jsonl"))
        record(row(task, spec, "refined", result, refined.largest_shift[0], len(refined.paths)))
    if args.pooled or args.pooled_only:
        pooled = refined_from(original, list(logs.values()), args.window)
        pooled.canal.save(folder / "pooled.npz")
        for spec in specs:
            result = run_episode(spec, canal=pooled.canal, session_log=str(folder / f"{spec.participant_id}_pooled.jsonl"))
            record(row(task, spec, "pooled", result, pooled.largest_shift[0], len(pooled.paths)))


def summary(rows) -> str:
    """The Markdown report: per task and canal, mean ± SD (N), and the paired difference to the original.

    Only participants who did the task on every canal count (a study stopped midway stays paired).
    """
    from scipy.stats import wilcoxon

    lines = ["| task | canal | N | corrections | correction time (s) | Δ corrections | Δ time (s) | Wilcoxon p (count, time) | completed | success |",
             "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for task in dict.fromkeys(r["task"] for r in rows):
        canals = dict.fromkeys(r["canal"] for r in rows if r["task"] == task)
        done = set.intersection(*({r["participant"] for r in rows if r["task"] == task and r["canal"] == c} for c in canals))
        base = {r["participant"]: r for r in rows if r["task"] == task and r["canal"] == "original" and r["participant"] in done}
        for canal in canals:
            mine = [r for r in rows if r["task"] == task and r["canal"] == canal and r["participant"] in base]
            if len(mine) < 2:
                continue  # nothing to compare with (e.g. --pooled-only: give --report both CSV files)
            count = np.array([r["corrections"] for r in mine], dtype=float)
            seconds = np.array([r["correction_time"] for r in mine], dtype=float)
            cells = [task, canal, str(len(mine)), f"{count.mean():.1f} ± {count.std(ddof=1):.1f}",
                     f"{seconds.mean():.1f} ± {seconds.std(ddof=1):.1f}"]  # fmt: skip
            if canal == "original":
                cells += ["", "", ""]
            else:
                d_count = count - np.array([base[r["participant"]]["corrections"] for r in mine])
                d_time = seconds - np.array([base[r["participant"]]["correction_time"] for r in mine])
                p = [wilcoxon(d).pvalue if np.any(d != 0) else 1.0 for d in (d_count, d_time)]
                cells += [f"{d_count.mean():+.1f} ± {d_count.std(ddof=1):.1f}", f"{d_time.mean():+.1f} ± {d_time.std(ddof=1):.1f}",
                          f"{p[0]:.3f}, {p[1]:.3f}"]  # fmt: skip
            cells += [f"{sum(int(r['completed']) for r in mine)}/{len(mine)}", f"{np.mean([r['success'] for r in mine]):.2f}"]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def trace(folder: Path, original: Canal, given: Path | None = None) -> str:
    """Where the correction time went: per canal, per end and visit, what the corrections did.

    Reads the session logs ``P*_<canal>.jsonl`` in ``folder`` and their canals (``P*_refined.npz``,
    ``pooled.npz``, or ``given``, the ``--canal`` of a held-out run). A *visit* is a stay in the
    last :data:`END_ZONE` metres at one end (the k-th at that end; the first at the start is where
    the run begins). For each the table gives the
    corrections, their time, the radius there, how far from the centre the target was when each
    correction began (where the ratio rule had carried it) and ended, and how far it moved it.
    """
    groups: dict[tuple, list] = {}
    for log in sorted(folder.glob("P*_*.jsonl")):
        participant, name = log.stem.split("_", 1)
        file = folder / ("pooled.npz" if name == "pooled" else f"{participant}_{name}.npz")
        if given is not None and name == given.stem:
            file = given
        canal = original if name == "original" else Canal.load(file)
        session = SessionLog.read_jsonl(log)
        arrivals = _arrivals(session.of_kind("path"), canal.length)
        for c in session.of_kind("correction"):
            end = "start" if c["s"] < 0.5 * canal.length else "far"
            visit = sum(1 for arrived, at in arrivals if at == end and arrived <= c["start"] + 1e-9)
            radius = float(np.interp(c["s"], canal.s, canal.radii))
            began = radius * c["rho_start"] * np.array([np.cos(c["phi_start"]), np.sin(c["phi_start"])])
            ended = radius * c["rho_end"] * np.array([np.cos(c["phi_end"]), np.sin(c["phi_end"])])
            groups.setdefault((name, end, visit), []).append(
                (c["duration"], radius, np.linalg.norm(began), np.linalg.norm(ended), np.linalg.norm(ended - began)))
    lines = ["| canal | end | visit | corrections | time (s) | s per correction | radius (cm) | began (cm from centre) | ended (cm) | moved (cm) |",
             "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for (name, end, visit), values in sorted(groups.items()):
        v = np.array(values)
        lines.append(f"| {name} | {end} | {visit} | {len(v)} | {v[:, 0].sum():.1f} | {v[:, 0].mean():.2f} | "
                     f"{100 * v[:, 1].mean():.2f} | {100 * v[:, 2].mean():.2f} | {100 * v[:, 3].mean():.2f} | {100 * v[:, 4].mean():.2f} |")  # fmt: skip
    return "\n".join(lines)


#: How near an end the target must come for a stay there to count as a visit (trace), m.
END_ZONE = 0.1


def _arrivals(records, length: float) -> list[tuple[float, str]]:
    """When the target entered each end's zone, (time, "start" or "far"), in order."""
    arrivals, inside = [], None
    for r in records:
        at = "start" if r["s"] <= END_ZONE else "far" if r["s"] >= length - END_ZONE else None
        if at is not None and at != inside:
            arrivals.append((r["t"], at))
        inside = at
    return arrivals


def _typed(entry: dict) -> dict:
    """A row read back from results.csv, with its numbers as numbers."""
    return {k: (v if k in ("task", "participant", "canal") else float(v)) for k, v in entry.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=["painting", "relocation", "laundry"])
    parser.add_argument("--participants", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--window", type=float, default=DEFAULT_WINDOW, help="canalsa refine --window, m")
    parser.add_argument("--population", default="default", choices=sorted(POPULATIONS),
                        help="participants' parameter preset (the knobs are printed and saved in user_model.json)")  # fmt: skip
    parser.add_argument("--pooled", action="store_true", help="also one canal per task refined from everyone's logs")
    parser.add_argument("--pooled-only", action="store_true",
                        help="only the pooled canal, from the original logs an earlier run left in --out")  # fmt: skip
    parser.add_argument("--canal", type=Path, help="run this canal (e.g. pooled.npz of another seed) instead of refining")
    parser.add_argument("--out", type=Path, default=Path("out/refine_study"))
    parser.add_argument("--report", type=Path, nargs="+", metavar="CSV", help="only print the table of earlier results.csv files")
    parser.add_argument("--trace", type=Path, metavar="FOLDER", help="only print where the correction time went (a task folder; with --canal for a held-out run)")
    args = parser.parse_args(argv)
    if args.trace:
        print(trace(args.trace, condition_named("ours").canal(args.trace.name), args.canal))
        return 0
    if args.report:
        print(summary([_typed(r) for path in args.report for r in csv.DictReader(open(path))]))
        for folder in dict.fromkeys(path.parent for path in args.report):
            if (folder / "user_model.json").exists():
                print(f"\n{folder} user model: {json.dumps(json.loads((folder / 'user_model.json').read_text()))}")
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    settings = user_model_settings(args)
    (args.out / "user_model.json").write_text(json.dumps(settings, indent=2) + "\n")
    print("user model: " + json.dumps(settings), file=sys.stderr, flush=True)
    started = time.perf_counter()
    rows: list[dict] = []
    with open(args.out / ("pooled.csv" if args.pooled_only else "results.csv"), "w", newline="") as args.csv_file:
        writer = csv.DictWriter(args.csv_file, FIELDS)
        writer.writeheader()
        for task in args.tasks:
            run_task(task, args, writer, rows)
    print(summary(rows))
    print(f"\n{len(rows)} episodes in {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
