"""How the checkpoints beside this file were made, with the code of commit 80045d3 (the last before scratch buffers
were retired and the compiled path became hooks): ``git archive 80045d3 | tar -x -C OLD`` and then
``python make_old_checkpoints.py OLD/src tests/old_checkpoints 4`` (pause at the 4th question, about 4,000 samples).
tests/test_checkpoints.py resumes each with today's code; run with today's code, this script does not work: the
point is the old format. They were made on the OpenBLAS kernel SkylakeX, which only ARS's bits depend on
(test_checkpoints.OLD_CHECKPOINT_BLAS; paper/errata.md E21)."""
import sys
from pathlib import Path

sys.path.insert(0, sys.argv[1])
from experiment import RunPaused, RunSpec, run

CASES = [("rac", "paper"), ("pdrac", "authors"), ("ars", "paper"), ("ppo_linear", "paper")]


def pause_at(question: int):
    """should_pause for run(): yes from its ``question``-th call on."""
    asks = {"n": 0}

    def should_pause() -> bool:
        asks["n"] += 1
        return asks["n"] >= question
    return should_pause


for algo, preset in CASES:
    spec = RunSpec(problem="inverted_pendulum", algo=algo, preset=preset, seed=1, steps=6000, eval_every=2000,
                   eval_episodes=1, best_retest_episodes=2)
    path = Path(sys.argv[2]) / f"inverted_pendulum-{algo}-{preset}.npz"
    try:
        run(spec, checkpoint_path=path, checkpoint_every=1000, should_pause=pause_at(int(sys.argv[3])))
        print("did not pause", algo)
    except RunPaused as paused:
        print(algo, preset, "paused at", paused.samples, path.stat().st_size)
