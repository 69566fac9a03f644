#!/usr/bin/env bash
# The one entry point of the PD-RAC reproduction artifact.
#
#   ./run_all.sh                 set up .venv, then run the main job (all stages, in paper order)
#   ./run_all.sh test            set up .venv, then run the test suite
#   ./run_all.sh STAGE [STAGE..] run only these stages
#   ./run_all.sh --profile P ... choose the training profile (default: quick)
#   ./run_all.sh verify [RUN_FOLDER... | --cell CELL] [--record]
#                                rerun committed runs (everything after verify goes to src/verify.py)
#   ./run_all.sh campaign --max-hours H [--workers N] [--seeds S] [--cells C]
#                                the paper-budget claims campaign, time-boxed
#   ./run_all.sh mujoco --max-hours H [--workers N] [--seeds S]
#                                the step-size finding on MuJoCo's pendulums at 5M, time-boxed
#   ./run_all.sh --help          list stages and profiles
#
# This script only sets up the environment and orders the stages; every stage lives in src/.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"

MAIN_STAGES=(derivations fig1 notebook train tables figures report)
ALL_STAGES=(derivations fig1 notebook train tables figures report test verify benchmark mutants campaign control rho_k switches history mujoco rescore render)
PROFILES=(smoke quick medium paper)
PROFILE=quick
MAX_HOURS=""
WORKERS=""
SEEDS=""
CELLS=""
VERIFY_ARGS=()

usage() {
  cat <<EOF
Usage: ./run_all.sh [--profile PROFILE] [--max-hours H] [--workers N] [--seeds S] [--cells C] [STAGE ...]
       ./run_all.sh [STAGE ...] verify [RUN_FOLDER... | --cell CELL] [--record]   (verify last: the rest is its)

With no stage, runs the main job: ${MAIN_STAGES[*]} (in paper order).

Stages:
  derivations  Sec. III-A/B: numerical checks of Eqs. 8-19 (src/derivations.py)
  fig1         Sec. III-B: the Fig. 1 bias illustration (src/fig1_bias.py)
  notebook     Sec. III: execute the derivation walkthrough notebook in place
               (notebooks/sec3_primal_dual_derivation.ipynb, via src/notebook_walkthrough.py)
  train        Sec. V-C: the profile's sweep (src/sweep.py): all six problems x the four
               algorithms x the profile's presets and seeds; complete runs are skipped
  tables       Sec. V-B/VI: the runs table data/results/runs.csv (src/tabulate_runs.py), the verdicts
               paper/verdicts.json (src/judge_claims.py), Table I, Table II with its statistics, the
               evaluation-protocol finding, the controls' tables and figures, from data/ (src/table1.py,
               table2.py, eval_protocol.py, matched_control.py, rho_k_sweep.py, authors_switches.py,
               code_history.py, mujoco_control.py)
  figures      Sec. VI-A: Fig. 3 learning curves from data/ (src/fig3_curves.py)
  report       paper/REPORT.md, README.md's generated blocks (src/report.py, from paper/verdicts.json,
               data/ and paper/tables/) and notebooks/results.ipynb executed in place
  test         the test suite on both cores (pytest -n 2 tests/)
  verify       rerun a sample of the committed runs (one medium run per algorithm and a quick one) and compare
               them with the shipped files byte for byte (src/verify.py; a few minutes on 2 cores); every
               argument after it goes to src/verify.py: ./run_all.sh verify RUN_FOLDER... or
               --cell PROFILE/PROBLEM/ALGO-PRESET, and --record to add each rerun to the ledger
  benchmark    throughput against raw env stepping and stable-baselines3 (src/benchmark.py;
               not part of the main job: it takes a while and wants a quiet machine)
  mutants      the mutation check: single-line bugs in the equations' code, each run against the
               tests that must catch it (src/mutants.py; not part of the main job: about 10 minutes)
  campaign     the claims campaign at the paper's 5M samples (src/campaign.py), time-boxed by
               --max-hours H (running runs checkpoint and stop before H; rerun to resume), on
               --workers N (default 1), on --seeds S (default 0-4; 5-9 is stage two) and
               --cells C (default all, e.g. lunar_lander/pdrac-authors; a cell's seeds together);
               writes data/results/claims/PROGRESS.md, then reruns tables, figures and report
  control      the matched-settings control (src/matched_control.py): PD-RAC against RAC with
               PD-RAC's step sizes, authors preset, 6 settings x 4 arms x 10 seeds at 170k samples
               (1.4 core-hours as committed; data/results/runs.csv); the tables stage re-reads its runs
  rho_k        PD-RAC's rho x K sensitivity (src/rho_k_sweep.py): paper preset, rho in
               {0.5, 0.8, 0.95, 1} x K in {1, 3, 5, 10} (K = 1 is RAC to the bit whatever rho: run once),
               three Bullet problems, seeds 0-4 (1.0 core-hour as committed); the tables stage re-reads its runs
  switches     why the authors' PD-RAC falls short at 5M (src/authors_switches.py): on IDP and InvertedPendulum
               each of the authors' departures from Table I set back one at a time, 5M samples, --seeds S (default
               0-4), time-boxed by --max-hours H on --workers N (6.6 core-hours projected); the tables stage
               re-reads its runs
  history      whether an earlier state of the authors' code accounts for a Table II gap (src/code_history.py):
               the code of 21 November 2018 (the last edit of their 31-seed scripts) on LunarLander's RAC, ARS
               and PPO-Linear and on IDP's and InvertedPendulum's PD-RAC, 5M samples, --seeds S (default 0-4),
               time-boxed by --max-hours H on --workers N (2.4 core-hours projected), --cells C to train only
               some (e.g. inverted_pendulum/pdrac); the tables stage re-reads its runs
  mujoco       the step-size finding on a second simulator (src/mujoco_control.py): PD-RAC, RAC and RAC with
               PD-RAC's step sizes (authors preset) on MuJoCo's InvertedPendulum-v5 and InvertedDoublePendulum-v5
               (not in the paper), 5M samples, --seeds S (default 0-4), time-boxed by --max-hours H on --workers N
               (3.6 core-hours projected for the 30 runs); the tables stage re-reads its runs
  rescore      the committed policies re-scored under every evaluation scheme of the authors
               (src/eval_protocol.py --rescore; about 40 minutes on one core, the 5M policies included)
  render       GIFs of the best committed policy per problem and algorithm
               (src/render_policies.py -> paper/figures/policies/)

Profiles (for the train stage; defined in src/runs/profiles.py):
  smoke   2,000 samples per run, seed 0, paper preset: a plumbing check only
  quick   150,000 samples per run, seeds 0-2, paper preset (default)
  medium  170,000 samples per run, seeds 0-4, both presets (44 min on 2 cores; committed)
  paper   the paper's protocol: 5M samples, seeds 0-29, both presets (a cluster job)
  claims  5M samples, the runs the Sec. VI verdicts stand on: run by the campaign stage, not train
          (5-10 seeds per cell, not the paper's 30: data/results/claims/PROGRESS.md)

The environment: .venv is created from environment.txt with plain pip when it is missing,
and rebuilt when environment.txt changes. Set PYTHON to choose the interpreter (Python 3.11).
EOF
}

fail() { echo "run_all.sh: $*" >&2; exit 1; }

# ---------------------------------------------------------------- arguments
STAGES=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --profile)
      [ $# -ge 2 ] || fail "--profile needs a value: one of ${PROFILES[*]}"
      PROFILE="$2"; shift 2 ;;
    --profile=*) PROFILE="${1#--profile=}"; shift ;;
    --max-hours)
      [ $# -ge 2 ] || fail "--max-hours needs a number of hours"
      MAX_HOURS="$2"; shift 2 ;;
    --workers)
      [ $# -ge 2 ] || fail "--workers needs a number"
      WORKERS="$2"; shift 2 ;;
    --seeds)
      [ $# -ge 2 ] || fail "--seeds needs seeds, e.g. 5-9"
      SEEDS="$2"; shift 2 ;;
    --cells)
      [ $# -ge 2 ] || fail "--cells needs cell names, e.g. lunar_lander/pdrac-authors"
      CELLS="$2"; shift 2 ;;
    verify) STAGES+=(verify); shift; VERIFY_ARGS=("$@"); break ;;   # the rest is verify's (src/verify.py)
    -*) fail "unknown option '$1' (see ./run_all.sh --help)" ;;
    *)
      valid=0
      for s in "${ALL_STAGES[@]}"; do [ "$1" = "$s" ] && valid=1; done
      [ "$valid" = 1 ] || fail "unknown stage '$1'; valid stages: ${ALL_STAGES[*]}"
      STAGES+=("$1"); shift ;;
  esac
done
valid=0
for p in "${PROFILES[@]}"; do [ "$PROFILE" = "$p" ] && valid=1; done
[ "$valid" = 1 ] || fail "unknown profile '$PROFILE'; valid profiles: ${PROFILES[*]}"
[ ${#STAGES[@]} -gt 0 ] || STAGES=("${MAIN_STAGES[@]}")

# ---------------------------------------------------------------- environment
PYTHON="${PYTHON:-python3}"
VENV="$ROOT/.venv"
STAMP="$VENV/.environment.txt"

ensure_venv() {
  if [ -x "$VENV/bin/python" ] && cmp -s environment.txt "$STAMP"; then
    return 0
  fi
  command -v "$PYTHON" >/dev/null || fail "no '$PYTHON' on PATH; set PYTHON to a Python 3.11 interpreter"
  version="$("$PYTHON" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
  [ "$version" = "3.11" ] || echo "run_all.sh: warning: environment.txt is pinned for Python 3.11, '$PYTHON' is $version" >&2
  echo "== setting up .venv from environment.txt (first run or environment.txt changed) =="
  rm -rf "$VENV"
  "$PYTHON" -m venv "$VENV" || fail "could not create $VENV"
  log="$ROOT/.venv-install.log"
  if ! "$VENV/bin/python" -m pip install --disable-pip-version-check -r environment.txt >"$log" 2>&1; then
    tail -n 30 "$log" >&2
    rm -rf "$VENV"
    fail "pip install -r environment.txt failed (full log: $log)"
  fi
  mv "$log" "$VENV/pip-install.log"
  cp environment.txt "$STAMP"
}
ensure_venv
PY="$VENV/bin/python"

# Small matrices: BLAS threads only add overhead and make timings noisy.
export OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 OMP_NUM_THREADS=1
export MPLBACKEND=Agg PYTHONHASHSEED=0

# ---------------------------------------------------------------- stages
run_stage() {
  case "$1" in
    derivations) "$PY" src/derivations.py ;;
    fig1)        "$PY" src/fig1_bias.py ;;
    notebook)    "$PY" src/notebook_walkthrough.py ;;
    train)       "$PY" src/sweep.py --profile "$PROFILE" ;;
    tables)      "$PY" src/tabulate_runs.py && "$PY" src/judge_claims.py \
                   && "$PY" src/table1.py >/dev/null && "$PY" src/table2.py >/dev/null && "$PY" src/eval_protocol.py \
                   && "$PY" src/matched_control.py --no-train --quiet >/dev/null \
                   && "$PY" src/matched_control.py --profile claims --no-train --quiet >/dev/null \
                   && "$PY" src/rho_k_sweep.py --no-train --quiet >/dev/null \
                   && "$PY" src/authors_switches.py --no-train --quiet >/dev/null \
                   && "$PY" src/authors_switches.py --reverse --no-train --quiet >/dev/null \
                   && "$PY" src/code_history.py --no-train --quiet >/dev/null \
                   && "$PY" src/mujoco_control.py --no-train --quiet >/dev/null ;;
    figures)     "$PY" src/fig3_curves.py ;;
    report)      "$PY" src/report.py && "$PY" src/notebook_walkthrough.py --notebook results ;;
    benchmark)   "$PY" src/benchmark.py ;;
    mutants)     "$PY" src/mutants.py ;;
    campaign)    "$PY" src/campaign.py ${MAX_HOURS:+--max-hours "$MAX_HOURS"} ${WORKERS:+--workers "$WORKERS"} \
                   ${SEEDS:+--seeds "$SEEDS"} ${CELLS:+--cells "$CELLS"} \
                   && run_stage tables && run_stage figures && run_stage report ;;   # the box's runs in every page
    control)     "$PY" src/matched_control.py ${MAX_HOURS:+--max-hours "$MAX_HOURS"} ${WORKERS:+--workers "$WORKERS"} ;;
    rho_k)       "$PY" src/rho_k_sweep.py ${MAX_HOURS:+--max-hours "$MAX_HOURS"} ${WORKERS:+--workers "$WORKERS"} ;;
    switches)    "$PY" src/authors_switches.py ${MAX_HOURS:+--max-hours "$MAX_HOURS"} ${WORKERS:+--workers "$WORKERS"} \
                   ${SEEDS:+--seeds "$SEEDS"} ;;
    history)     "$PY" src/code_history.py ${MAX_HOURS:+--max-hours "$MAX_HOURS"} ${WORKERS:+--workers "$WORKERS"} \
                   ${SEEDS:+--seeds "$SEEDS"} ${CELLS:+--cells "$CELLS"} ;;
    mujoco)      "$PY" src/mujoco_control.py ${MAX_HOURS:+--max-hours "$MAX_HOURS"} ${WORKERS:+--workers "$WORKERS"} \
                   ${SEEDS:+--seeds "$SEEDS"} ;;
    rescore)     "$PY" src/eval_protocol.py --rescore ;;
    render)      "$PY" src/render_policies.py ;;
    test)        "$PY" -m pytest -n 2 tests/ ;;
    verify)      "$PY" src/verify.py ${VERIFY_ARGS[@]+"${VERIFY_ARGS[@]}"} ;;
  esac
}

for stage in "${STAGES[@]}"; do
  echo "== stage: $stage (profile: $PROFILE) =="
  start=$SECONDS
  if ! run_stage "$stage"; then
    fail "stage '$stage' failed; stopping (later stages not run)"
  fi
  echo "== stage $stage done in $((SECONDS - start)) s =="
done
