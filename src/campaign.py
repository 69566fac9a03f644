"""Sec. V-C at the paper's budget: the runs Table II's claims stand on, accumulated in time boxes.

The full protocol (1,440 runs of 5M samples) is a cluster job; the cells the claims of Sec. VI rest on fit
small machines when runs accumulate across many short stretches. This script runs the ``claims`` profile
(5M samples, a 5-episode test every 10,000) for these arms on each problem:

  * PD-RAC and RAC under both presets (the paper's central comparison, as printed and as the code ran);
  * PPO-Linear and ARS under the ``paper`` preset (the competitors as Table I states them);
  * the matched-settings control: RAC under the ``authors`` preset with PD-RAC's step sizes of that preset
    (their PD-RAC ran with 2x-6x RAC's; does PD-RAC beat RAC when both get the same?).

Problems: InvertedPendulum, InvertedDoublePendulum, InvertedPendulumSwingup, LunarLander, MountainCar, then
BipedalWalker (the slowest: its runs start only after every other run asked for, one cell's seeds at a time, so that
its verdicts come pair of cells by pair). Seeds 0-4 are the first stage, 5-9 the second. Stage two runs in the order
of what a run can decide (``--order value``, the default for seeds beyond 0-4): a cell's five seeds together, first
the cells whose inconclusive tests at 5M (claims.py's verdicts of the run folders) 10 seeds could decide, the MDD
projected from stage one's spreads (open_questions), then the cheapest; BipedalWalker's cells only where they could
decide one; ``--dry-run`` prints the order and why. With ``--max-hours`` the sweep stops shortly before the box
ends, checkpointing running runs at an episode boundary (their checkpoints are committed, so another machine resumes
them), and writes the ledger data/results/claims/PROGRESS.md: per cell runs complete / running / left, how far each
paused run is, core-hours spent and left (projected at the pace the campaign's own runs took: campaign_pace), and
the commits the runs started from (over stage one in every cell and stage two in the cells it runs, whatever
--seeds and --problems say, so two campaigns on disjoint seeds, one per core, leave a whole ledger; the cells stage
two leaves at five seeds are named).

    python src/campaign.py --max-hours 2 --workers 1        # ./run_all.sh campaign --max-hours 2
    python src/campaign.py --dry-run                         # the runs and their projected core-hours
    python src/campaign.py --seeds 5-9 --dry-run             # stage two's order, cell by cell, and why
    python src/campaign.py --seeds 5-9 --ledger-only         # PROGRESS.md from the run folders as they are
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from algorithms.names import parse_names
from analysis.campaign_plan import (
    ARMS,
    CELL_IDS,
    PACE_SOURCE,
    PROBLEMS,
    PROFILE,
    campaign_pace,
    cell_specs,
    claim_specs,
    ledger_specs,
    progress,
    questions_now,
    stage_two_cells,
    value_order,
)
from analysis.claims import Stage
from analysis.render_campaign import ledger, order_lines
from analysis.runs_table import publish
from runs.batch import SweepOptions, print_plan, resumable_line, run_sweep
from runs.cli import nonempty, nonempty_path, parse_seeds
from runs.experiment import DEFAULT_OUT
from runs.folders import RunFolderError, check_output, run_folder


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", default="0-4", type=nonempty,
                        help="seeds (default 0-4, the first stage; 5-9 is the second)")
    parser.add_argument("--problems", default="all", type=nonempty,
                        help="run only these problems (default all: the five, then BipedalWalker, the slowest, "
                             "whose runs start after all the others'; the ledger always covers every cell)")
    parser.add_argument("--algo", default="all", type=nonempty,
                        help="run only the arms of these algorithms, e.g. ppo_linear after a change to its "
                             "numerics (default all; the ledger always covers every cell)")
    parser.add_argument("--cells", type=nonempty,
                        help="run only these cells, a cell's seeds together, in the order given, "
                             "e.g. lunar_lander/pdrac-authors,lunar_lander/rac-authors-matched (overrides "
                             "--problems and --algo; the ledger always covers every cell)")
    parser.add_argument("--order", choices=("auto", "listed", "value"), default="auto",
                        help="listed: the problems' and arms' order (seed-major, BipedalWalker last); value: stage "
                             "two's order, the cells whose open tests 10 seeds could decide first, a cell's seeds "
                             "together (judged from the run folders under --out as they are); --dry-run prints it "
                             "with the reasons. auto (default): listed for stage one's seeds 0-4, value for any "
                             "other")
    parser.add_argument("--max-hours", type=float, help="time box (see sweep.py --max-hours)")
    parser.add_argument("--workers", type=int, default=1,
                        help="parallel runs (default 1: one worker while you use the other core)")
    parser.add_argument("--out", type=nonempty_path, default=DEFAULT_OUT,
                        help=f"root of the run folders (default {DEFAULT_OUT})")
    parser.add_argument("--dry-run", action="store_true", help="print the runs and their projected cost only")
    parser.add_argument("--ledger-only", action="store_true",
                        help="only rewrite the ledger (PROGRESS.md) from the run folders, e.g. after a box that an "
                             "older commit ran")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    try:
        seeds = parse_seeds(args.seeds)
        algos = parse_names("algorithm", args.algo, sorted({arm[0] for arm in ARMS}))
        asked = parse_names("problem", args.problems, list(PROBLEMS))
        problems = [p for p in PROBLEMS if p in asked]          # the campaign's order, whatever the order asked
        cells = list(dict.fromkeys(parse_names("cell", args.cells, list(CELL_IDS)))) if args.cells else None
        if args.max_hours is not None and not args.max_hours > 0:
            raise ValueError(f"--max-hours must be > 0, got {args.max_hours}")
        if args.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {args.workers}")
        check_output(args.out, folder=True)
    except (ValueError, RunFolderError) as err:
        parser.error(str(err))
    order = args.order if args.order != "auto" else "listed" if set(seeds) <= set(Stage.ONE.seeds) else "value"
    questions, seeds_now = questions_now(Path(args.out))       # the verdicts of the run folders as they are now
    # the ledger covers both stages whatever --seeds and --problems say (two campaigns on disjoint seeds leave a
    # whole one): stage one in every cell, stage two in the cells it runs
    staged = stage_two_cells(questions)
    covered = ledger_specs(seeds, Path(args.out), staged)
    pace = campaign_pace(covered, Path(args.out))
    if args.ledger_only:
        publish(ledger(progress(covered, Path(args.out), pace)), Path(args.out) / PROFILE.name / "PROGRESS.md")
        print(f"ledger: {Path(args.out) / PROFILE.name / 'PROGRESS.md'}")
        return 0
    if order == "value" and not cells:
        plan = [c for c in value_order(questions, pace, seeds_now) if CELL_IDS[c["cell"]][0] in problems
                and CELL_IDS[c["cell"]][1][0] in algos]
        print("\n".join(order_lines(plan)))
        cells = [c["cell"] for c in plan]
    chosen = (cell_specs(cells, seeds) if cells is not None else
              [spec for spec in claim_specs(problems, seeds) if spec.algo in algos])
    if not chosen:        # value order keeps BipedalWalker's cells only where 10 seeds could decide a test
        print(f"nothing to run: the value order keeps none of the cells of {', '.join(problems)} (BipedalWalker's "
              f"only where {Stage.TWO.total} seeds could decide an open test); they stay at the seeds they have")
        return 0
    print_plan(f"claims campaign on {', '.join(cells or problems)}, seed{'s' if len(seeds) > 1 else ''} {args.seeds}"
               + ("" if args.algo == "all" else f", algorithms {', '.join(algos)}"), chosen, args.out, args.workers,
               args.dry_run, pace, PACE_SOURCE)
    if args.dry_run:
        return 0
    outcomes = run_sweep(chosen, args.out, SweepOptions(
        args.workers, checkpoint_every=100_000, command=("campaign.py", *(sys.argv[1:] if argv is None else argv)),
        show_progress=not args.quiet, max_hours=args.max_hours))
    covered = ledger_specs(seeds, Path(args.out), staged)  # again: the runs this box started have folders now
    pace = campaign_pace(covered, Path(args.out))        # measured again, this box's runs included
    publish(ledger(progress(covered, Path(args.out), pace)), Path(args.out) / PROFILE.name / "PROGRESS.md")
    failed = [o for o in outcomes if o.status == "failed"]
    # a run this sweep left unstarted may have been completed meanwhile by a campaign on other seeds
    done_elsewhere = [o for o in outcomes if o.status == "paused" and o.samples == 0
                      and (run_folder(args.out, o.spec) / "run.json").exists()]
    left = [o for o in outcomes if o not in done_elsewhere and o.status != "held"]
    complete = sum(o.status in ("complete", "skipped") for o in outcomes) + len(done_elsewhere)
    held = [o for o in outcomes if o.status == "held"]
    print(f"{complete} of {len(outcomes)} runs complete"
          + (f" ({len(done_elsewhere)} of them by another process)" if done_elsewhere else "")
          + (f"; {len(held)} left to the live sweep computing them" if held else "")
          + f"; ledger: {Path(args.out) / PROFILE.name / 'PROGRESS.md'}")
    resumable = resumable_line(left, Path(args.out), pace)
    if resumable:
        print(resumable)
    for o in failed:
        print(f"  failed {run_folder(args.out, o.spec)}: {o.message}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
