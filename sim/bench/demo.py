"""``dompi demo``: the bus and the planner on their own, run and recorded (not ``make demo``,
which runs the whole distributed stack: ``dompi up --sim --scenario crossing_walk``).

What it shows, plainly:
1. the bus: a real zenoh router process and two more processes exchanging dompi messages through
   it, with the one-hop latency measured;
2. the planner: DO-MPPI driving the simulated robot through the paper's crossing experiment
   (``crossing_walk``) in the lockstep simulator, with ground-truth tracks of the people the
   lidar sees, against the same episode without the person (the response time).
Both go into one Rerun recording. The distributed stack (sim, lidar, tracker, planner and base
bridge as processes on the bus) is ``dompi up --sim``, which is what ``make demo`` runs.
"""

from __future__ import annotations

import sys

import numpy as np

from dompi.bench.bus import KINDS, format_table, run_bench


def record_bus(result: dict) -> None:
    import rerun as rr

    rr.log("bus/summary", rr.TextDocument(
        "One hop through a zenoh router between two processes.\n\n" + format_table(result),
        media_type=rr.MediaType.MARKDOWN), static=True)
    for kind in KINDS:
        rr.log(f"bus/{kind}/latency_ms", rr.SeriesLines(names=f"{kind} hop latency (ms)"),
               static=True)
        lat = np.asarray(result["latency_ms"][kind], dtype=np.float64)
        rr.send_columns(
            f"bus/{kind}/latency_ms",
            indexes=[rr.TimeColumn("message", sequence=np.arange(lat.size))],
            columns=rr.Scalars.columns(scalars=lat),
        )


def run_crossing(record: bool, seed: int = 0) -> dict:
    from sim import scenario
    from sim.bench.episode import run_episode, stream
    from sim.bench.registry import TruthTracks, make_planner
    from sim.bench.rerun_view import EpisodeRecorder

    episode = scenario.load("crossing_walk").episode(seed, stream(seed, 0, "scenario"))
    observer = EpisodeRecorder(episode) if record else None
    return run_episode(episode, make_planner("do_mppi"), TruthTracks(), 0, seed, observer=observer)


def run(args) -> int:
    print("dompi demo: (1) a zenoh router and two processes exchanging dompi messages through it;\n"
          "(2) DO-MPPI driving the simulated robot through the paper's crossing experiment in the\n"
          "lockstep simulator. The whole distributed stack is `dompi up --sim` (what `make demo`\n"
          "runs).", file=sys.stderr)
    if args.rerun:
        import rerun as rr

        rr.init("dompi_demo", spawn=False)
        rr.save(args.rerun)
    result = run_bench(count=args.count, rate_hz=500.0, warmup=100,
                       log=lambda s: print(s, file=sys.stderr))
    print(format_table(result))
    lost = sum(result[k]["lost"] for k in KINDS)
    print("bus: " + ("every message arrived" if lost == 0 else f"{lost} messages lost"))
    if args.rerun:
        record_bus(result)
    ep = run_crossing(record=bool(args.rerun))
    gap = ep.min_ped_gap_m
    response = ep.response_time_s
    print(f"crossing_walk with do_mppi: {ep.outcome} in {ep.sim_time_s:.2f} s, "
          f"closest approach {gap:.2f} m edge to edge, "
          + (f"response {response:.2f} s after first sight" if response is not None
             else "no change of course was needed"))
    if args.rerun:
        import rerun as rr

        rr.disconnect()
        print(f"Rerun recording: {args.rerun} (open with `rerun {args.rerun}`)")
    ok = lost == 0 and ep.success
    print("result: " + ("the bus delivered everything and the robot reached B safely" if ok
                        else "something failed (see above)"))
    return 0 if ok else 1
