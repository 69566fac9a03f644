"""Sec. VI's second stage: the runs table -> paper/verdicts.json, every claim of the paper and every Table II cell
judged by the fixed rules of analysis/claims.py, and what 10 seeds a side could decide of the tests still open
(analysis/campaign_plan.py's stage_two_plan: the claims campaign's stage two runs by it), and the ledger of reruns
(analysis/verifications.py: which committed runs were rerun, where, and whether identically).

    python src/judge_claims.py           # ./run_all.sh tables runs it after tabulate_runs.py
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from analysis.campaign_plan import judged
from analysis.claims import CLAIMS, VERDICTS_JSON, format_verdicts
from analysis.runs_table import RUNS_CSV, read_paper_table2, read_runs_table
from analysis.verifications import VERIFICATIONS_CSV, read_ledger


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--runs", type=Path, default=RUNS_CSV, help="the runs table (python src/tabulate_runs.py)")
    parser.add_argument("--verifications", type=Path, default=VERIFICATIONS_CSV,
                        help="the ledger of reruns (src/verify.py --record); its runs are named below its folder")
    parser.add_argument("--out", type=Path, default=VERDICTS_JSON)
    args = parser.parse_args(argv)
    try:
        table = read_runs_table(args.runs)
        paper = read_paper_table2()
        ledger = read_ledger(args.verifications)
        if table.empty:
            raise ValueError(f"{args.runs}: no runs (train some first: ./run_all.sh train)")
    except (OSError, ValueError, KeyError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    verdicts = judged(table, paper, ledger, args.verifications.parent)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(format_verdicts(verdicts))
    print(f"wrote {args.out} ({len(verdicts['budgets'])} budgets, {len(CLAIMS)} claims)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
