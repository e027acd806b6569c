"""Campaign throughput on Dask: runs per second at 1 and at all workers, parallel efficiency,
the engine's overhead against the runs' own wall time, and peak memory per worker.

    python benchmarks/campaign.py            # 100 runs: paper-identical, 5 controllers x 20 seeds
    python benchmarks/campaign.py --seeds 4  # quicker

campaign_overhead = (campaign wall x workers - sum of run walls) / sum of run walls, where a
run's wall is its stepping loop (RunMetrics.wall_s); it is reported with and without the
cluster's start-up (process spawn and first imports), which a long campaign amortises.
Say what else loads the machine when you quote these figures: `uptime` is printed.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import tempfile
from pathlib import Path

import pyarrow.parquet as pq

from scenarios.definition.campaign import campaign_from_dict
from scenarios.running.campaign import run_campaign


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def measure(seeds: int, workers: int, cache: Path) -> dict[str, float]:
    campaign = campaign_from_dict({"scenario": "paper-identical", "seeds": {"from": 1, "count": seeds}},
                                  "benchmark")
    folder = Path(tempfile.mkdtemp(prefix=f"campaign-{workers}w-"))
    os.environ["MOVING_SLIDE_CACHE"] = str(cache)
    report = run_campaign(campaign, folder / "out", workers=workers)
    walls = pq.read_table(folder / "out" / "runs.parquet", columns=["wall_s"]).column(0).to_pylist()
    runs = sum(walls)
    compute = report.wall_s - report.cluster_s
    return {"workers": workers, "runs": len(walls), "wall_s": report.wall_s, "cluster_s": report.cluster_s,
            "runs_per_s": len(walls) / report.wall_s, "runs_per_s_after_start": len(walls) / compute,
            "overhead": (report.wall_s * workers - runs) / runs,
            "overhead_after_start": (compute * workers - runs) / runs,
            "worker_rss_mb": report.worker_peak_rss_mb}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    args = parser.parse_args()
    cache = Path(tempfile.mkdtemp(prefix="campaign-gains-"))
    print("load:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    results = [measure(args.seeds, 1, cache), measure(args.seeds, os.cpu_count() or 1, cache)]
    for r in results:
        print(f"{r['workers']} worker(s): {r['runs']} runs in {r['wall_s']:.1f} s (cluster start "
              f"{r['cluster_s']:.1f} s): campaign_runs_per_s {r['runs_per_s']:.2f} "
              f"({r['runs_per_s_after_start']:.2f} after start); campaign_overhead "
              f"{r['overhead']:.1%} ({r['overhead_after_start']:.1%} after start)")
    one, many = results
    print(f"parallel efficiency at {many['workers']} workers: "
          f"{many['runs_per_s'] / (one['runs_per_s'] * many['workers']):.2f} "
          f"({many['runs_per_s_after_start'] / (one['runs_per_s_after_start'] * many['workers']):.2f} after start)")
    print(f"peak RSS per worker: {max(r['worker_rss_mb'] for r in results):.0f} MB "
          f"(driver: {peak_rss_mb():.0f} MB)")


if __name__ == "__main__":
    main()
