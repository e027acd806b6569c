"""``moving-slide campaign FILE|NAME --out DIR``: many runs on Dask, results in Parquet;
``moving-slide campaign summary DIR``: read a finished (or interrupted) campaign again."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from moving_slide.errors import BadInput
from scenarios.cli.commands.common import interrupted_exit, say

EXIT_RUNS_FAILED = 5  # the campaign finished, but some runs failed (a worker died twice, a synthesis failed)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "campaign", help="run a campaign (grid x controllers x seeds) on Dask; or 'campaign summary DIR'",
        description="Run every combination of a campaign file on Dask distributed (an embedded "
                    "LocalCluster by default, or --scheduler ADDRESS), appending one Parquet row "
                    "per run to DIR/runs.parquet, with DIR/summary.json. 'campaign summary DIR' "
                    "reads a campaign folder again.")
    parser.add_argument("target", metavar="FILE|NAME|summary",
                        help="a shipped campaign name, a .toml path, or 'summary'")
    parser.add_argument("folder", nargs="?", type=Path, default=None, metavar="DIR",
                        help="with 'summary': the campaign folder to read")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR", help="results folder")
    engine = parser.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=int, default=None, metavar="N",
                        help="processes of the embedded LocalCluster (default: one per core)")
    engine.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="an existing Dask scheduler, e.g. tcp://HOST:8786")
    parser.add_argument("--resume", action="store_true", help="skip the runs already in DIR")
    parser.add_argument("--record", choices=("none", "failed", "all"), default="none",
                        help="which runs leave a .rrd in DIR/recordings (default: none)")
    parser.add_argument("--figure", type=Path, default=None, metavar="FILE.png",
                        help="draw the summary figure (needs matplotlib)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.set_defaults(handler=handle)


def _progress_printer():
    """Runs done, failures and ETA on stderr: in place on a terminal, else every 5 s."""
    last = [0.0]
    tty = sys.stderr.isatty()

    def report(done: int, total: int, failed: int, elapsed: float) -> None:
        now = time.monotonic()
        if done not in (0, total) and not tty and now - last[0] < 5.0:
            return
        last[0] = now
        eta = f", ETA {elapsed / done * (total - done):.0f} s" if done else ""
        line = f"campaign: {done}/{total} groups, {failed} runs failed, {elapsed:.0f} s{eta}"
        try:
            sys.stderr.write(("\r" + line + ("\n" if done == total else "")) if tty else line + "\n")
            sys.stderr.flush()
        except OSError:
            pass  # a closed stderr never stops the campaign
    return report


def _summary(folder: Path, args: argparse.Namespace) -> dict:
    from scenarios.evaluation.campaign_summary import write_summary
    from scenarios.output.campaign_report import draw_campaign, summary_table

    summary = write_summary(folder)
    if args.json:
        print(json.dumps(summary, allow_nan=False))
    else:
        print(summary_table(summary))
    if args.figure is not None:
        draw_campaign(summary, args.figure)
        say(f"figure: {args.figure}")
    return summary


def _check_figure(args: argparse.Namespace) -> None:
    if args.figure is not None:
        from scenarios.output.figure import check_figure_path
        check_figure_path(args.figure)


def handle(args: argparse.Namespace) -> int:
    if args.target == "summary":
        if args.folder is None:
            raise BadInput("campaign summary: give the campaign folder (moving-slide campaign summary DIR)")
        _check_figure(args)
        _summary(args.folder, args)
        return 0
    if args.folder is not None:
        raise BadInput(f"campaign: unexpected argument {str(args.folder)!r} (the results folder is --out DIR)")
    if args.out is None:
        raise BadInput("campaign: --out DIR is required (the results folder)")
    from scenarios.definition.campaign import load_campaign
    from scenarios.running.campaign import estimate_seconds, plan, prepare_folder, run_campaign

    campaign = load_campaign(args.target)
    _check_figure(args)
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise BadInput(f"--workers: must be an integer in [1, 1024], got {args.workers}")
    done = prepare_folder(campaign, args.out, args.resume)  # refuses a wrong folder before any work
    todo = len([g for g in plan(campaign) if g.key not in done])
    workers = args.workers or (1 if args.scheduler else os.cpu_count() or 1)
    say(f"campaign {campaign.name}: {campaign.runs} runs ({len(campaign.cells)} cells x "
        f"{len(campaign.controllers)} controllers x {len(campaign.seeds)} seeds), {todo * len(campaign.controllers)} "
        f"to run; at least {estimate_seconds(campaign, todo, workers):.0f} s of stepping on {workers} "
        f"worker{'s' if workers > 1 else ''}" + (" (scheduler's workers: less)" if args.scheduler else ""))
    # the folder was checked (and the resume decision taken) above: continue it
    report = run_campaign(campaign, args.out, workers=args.workers, scheduler=args.scheduler,
                          resume=True, record=args.record, progress=_progress_printer())
    _summary(args.out, args)
    say(f"{report.runs_done} runs done, {report.groups_skipped * len(campaign.controllers)} already there, "
        f"{report.runs_failed} failed, {report.wall_s:.1f} s; results in {args.out}/runs.parquet")
    if report.interrupted:
        say("campaign: interrupted; every finished run is kept (resume it with --resume)")
        return interrupted_exit()
    return EXIT_RUNS_FAILED if report.runs_failed else 0
