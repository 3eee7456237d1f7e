"""`teleop cohort PROTOCOL... --participants N [--seed S] [--vary GAIN=LO:HI ...] [--workers W |
--scheduler ADDRESS] --out DIR` and `teleop cohort-analyze DIR`.

Exit codes: 0 every participant completed (and the analysis was written); 2 bad input (one message
saying what to fix; nothing was run); 3 at least one participant failed (each is in manifest.json with
its seed and a traceback summary; the others ran); 130 stopped by Ctrl+C (rerun the same command to
resume).
"""

from __future__ import annotations

import argparse
import os
import sys

EXIT_OK, EXIT_BAD_INPUT, EXIT_FAILED, EXIT_SIGINT = 0, 2, 3, 130


def cohort_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="teleop cohort", description="run protocols for a virtual cohort of "
                                "simulated participants on Dask, then analyse it as a group")
    p.add_argument("protocols", nargs="+", metavar="PROTOCOL",
                   help="one protocol per day, in day order; A.yaml,B.yaml: variants of that day that "
                   "participants alternate (P001 A, P002 B, ...), e.g. the two orders of a counterbalanced design")
    p.add_argument("--participants", type=int, required=True, metavar="N")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="cohort seed: the participants and their gains")
    p.add_argument("--vary", action="append", default=[], metavar="GAIN=LO:HI",
                   help="draw this gain per participant uniformly in [LO, HI] (repeatable), e.g. k_t=0.004:0.008")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=0, metavar="W",
                       help="worker processes of the local cluster (default: one per core)")
    where.add_argument("--scheduler", default="", metavar="ADDRESS",
                       help="an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (--out must be shared with its workers)")
    p.add_argument("--scheduler-timeout-s", type=float, default=15.0, metavar="S",
                   help="how long to try reaching --scheduler (default 15 s)")
    p.add_argument("--dashboard", default=None, metavar="HOST:PORT",
                   help="serve the local cluster's Dask dashboard there (e.g. 127.0.0.1:8787); default none")
    p.add_argument("--backend", default="sim", help="the rig of every session (default: sim)")
    p.add_argument("--out", required=True, metavar="DIR", help="the cohort folder (manifest, sessions, analysis)")
    p.add_argument("--no-analyze", action="store_true", help="run only; analyse later with teleop cohort-analyze")
    return p


def cohort_main(argv: list[str]) -> int:
    from app.cli_paths import input_file_problem, out_dir_problem
    from app.cohort.cluster import ClusterError
    from app.cohort.plan import PlanError, parse_vary
    from app.cohort.run import CohortInputError, CohortRequest, run_cohort

    args = cohort_parser().parse_args(argv)
    files = [f.strip() for arg in args.protocols for f in arg.split(",") if f.strip()]
    checks = [*(input_file_problem("", f, "a protocol file (protocols/*.yaml)") for f in files),
              out_dir_problem("--out", args.out)]
    problem = next((p for p in checks if p), None)
    if problem is None and args.workers < 0:
        problem = f"--workers {args.workers}: give a positive number of worker processes"
    if problem:
        print(f"teleop cohort: error: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        varies = tuple(parse_vary(v) for v in args.vary)
        if len({v.gain for v in varies}) != len(varies):
            raise PlanError("--vary: each gain at most once")
        req = CohortRequest(tuple(args.protocols), args.participants, args.seed, varies, args.out,
                            args.workers, args.scheduler, args.backend, args.scheduler_timeout_s)
        manifest = run_cohort(req, dashboard=args.dashboard)
    except (PlanError, CohortInputError, ClusterError) as err:
        print(f"teleop cohort: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"teleop cohort: stopped; rerun the same command to resume ({args.out}/manifest.json)", file=sys.stderr)
        return EXIT_SIGINT
    failed = [p for p in manifest["participants"] if p.get("status") != "completed"]
    for p in failed:
        err = p.get("error") or {}
        print(f"teleop cohort: {p['id']} (seed {p['seed']}) failed: {err.get('traceback', '')}", file=sys.stderr)
    rc = EXIT_OK
    if not args.no_analyze:
        rc = _analyze_after_run(args.out, args.workers, args.scheduler)
    if failed:
        print(f"teleop cohort: {len(failed)} of {len(manifest['participants'])} participant(s) failed "
              f"(seeds {', '.join(str(p['seed']) for p in failed)}); see {args.out}/manifest.json, fix, "
              "and rerun the same command to run them again", file=sys.stderr)
        return EXIT_FAILED
    return rc


def _analyze_after_run(folder: str, workers: int, scheduler: str) -> int:
    """The analysis at the end of `teleop cohort`: a cohort with nothing to analyse (no walking trial,
    say) is a note, not an error — the sessions ran; an output that cannot be written is exit 1."""
    from app.cohort.analyze import CohortAnalysisError, analyze_cohort

    try:
        print(analyze_cohort(folder, progress=lambda m: print(f"teleop cohort-analyze: {m}", file=sys.stderr,
                                                              flush=True), workers=workers or (os.cpu_count() or 1),
                             scheduler=scheduler))
    except CohortAnalysisError as err:
        print(f"teleop cohort: no group analysis: {err}", file=sys.stderr)
    except OSError as err:
        print(f"teleop cohort: the analysis could not be written ({err}); rerun teleop cohort-analyze {folder}",
              file=sys.stderr)
        return 1
    return EXIT_OK


def analyze_main(argv: list[str]) -> int:
    """`teleop cohort-analyze DIR`: cohort.csv, group statistics, power, figures and report.html."""
    from app.cohort.analyze import CohortAnalysisError, analyze_cohort

    p = argparse.ArgumentParser(prog="teleop cohort-analyze", description="group statistics of a cohort folder")
    p.add_argument("folder", metavar="DIR")
    p.add_argument("--out", default=None, metavar="DIR", help="where to write (default: DIR/analysis)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=1, metavar="W",
                       help="analyse the participants on a local Dask cluster of W processes (default 1: in this process)")
    where.add_argument("--scheduler", default="", metavar="ADDRESS", help="... or on an existing Dask cluster")
    args = p.parse_args(argv)
    try:
        written = analyze_cohort(args.folder, args.out, progress=lambda m: print(f"teleop cohort-analyze: {m}",
                                                                               file=sys.stderr, flush=True),
                                 workers=args.workers, scheduler=args.scheduler)
    except CohortAnalysisError as err:
        print(f"teleop cohort-analyze: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(written)
    return EXIT_OK
