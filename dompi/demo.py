"""``dompi demo``: the most complete end-to-end path dompi has today, run and recorded.

What it shows, plainly: a real zenoh router process and two more processes exchanging real dompi
messages through it (scan-sized and CmdVel), with the one-hop latency measured and written to a
Rerun recording. The simulated robot stack (sim, lidar, tracker, planner, base bridge) is not built
yet; when it is, ``make demo`` runs ``dompi up --sim`` instead.
"""

from __future__ import annotations

import sys

import numpy as np

from .bench.bus import KINDS, format_table, run_bench


def record(result: dict, path: str) -> None:
    import rerun as rr

    rr.init("dompi_demo", spawn=False)
    rr.save(path)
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
    rr.disconnect()


def run(args) -> int:
    print("dompi demo: a zenoh router and two processes exchanging dompi messages through it.\n"
          "The simulated robot stack is not built yet; this shows the runtime it will run on.",
          file=sys.stderr)
    result = run_bench(count=args.count, rate_hz=500.0, warmup=100,
                       log=lambda s: print(s, file=sys.stderr))
    print(format_table(result))
    if args.rerun:
        record(result, args.rerun)
        print(f"Rerun recording: {args.rerun} (open with `rerun {args.rerun}`)")
    lost = sum(result[k]["lost"] for k in KINDS)
    print("result: " + ("every message arrived" if lost == 0 else f"{lost} messages lost"))
    return 0 if lost == 0 else 1
