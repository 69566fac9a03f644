"""Fingerprints of the compiled path's numerics, recorded from the code that made the committed runs.

Every committed run (and the claims campaign's 5M runs, which accumulate over many sessions) must rerun
byte-identically with the shipped code, so a speed-up of compiled.py may change how fast it computes but
not one bit of what it computes. ``fingerprint`` trains a short run on the compiled path and hashes every
learned array, the training returns and a deterministic test episode; tests/test_compiled.py compares it
with FINGERPRINTS. Regenerate (only together with all committed data) with
``python tests/compiled_fingerprints.py`` and paste its output below.
"""
from __future__ import annotations

import hashlib
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "src"))

SAMPLES = 3_000
CASES = [("rac", "paper", ()), ("rac", "authors", ()), ("pdrac", "paper", ()), ("pdrac", "authors", ()),
         ("pdrac", "authors", (("window_off_by_one", False),)), ("ars", "paper", ()), ("ars", "authors", ()),
         ("ppo_linear", "paper", ()), ("ppo_linear", "authors", ())]
"""(algorithm, preset, overrides): each actor rule, both optimisers, ARS's compiled bookkeeping, and
PPO-Linear's compiled batch passes under both presets (the authors' schedules and value loss)."""


def fingerprint(problem: str, algo: str, preset: str, overrides: tuple = ()) -> str:
    """sha256 (first 16 hex digits) of a SAMPLES-sample compiled run: parameters, returns, one test episode."""
    from algorithms.agents import ALGORITHMS
    from algorithms.problems import derive_seeds, get_problem, make_env
    from runs.experiment import RunSpec, evaluate, resolve_config

    spec = RunSpec(problem=problem, algo=algo, preset=preset, steps=SAMPLES,
                   overrides={**dict(overrides), "learner": "compiled"})
    seeds = derive_seeds(7)
    agent = ALGORITHMS[algo][1](make_env(get_problem(problem)), resolve_config(spec),
                                np.random.default_rng(seeds.agent), seeds.train_env, SAMPLES)
    agent.train(SAMPLES // 3)                  # two calls: what is carried between them counts too
    agent.train(SAMPLES - SAMPLES // 3)
    digest = hashlib.sha256()
    for key, value in sorted(agent.parameters().items()):
        digest.update(key.encode() + np.ascontiguousarray(value, dtype=np.float64).tobytes())
    digest.update(np.array(agent.finished_episode_returns, dtype=np.float64).tobytes())
    returns, lengths = evaluate(agent, make_env(get_problem(problem)), 1, seeds.eval_env)
    digest.update(np.array(returns, dtype=np.float64).tobytes() + np.array(lengths, dtype=np.int64).tobytes())
    return digest.hexdigest()[:16]


FINGERPRINTS: dict[tuple[str, str, str, tuple], str] = {
    ('bipedal_walker', 'rac', 'paper', ()): '84fe5f7ac4a95d66',
    ('bipedal_walker', 'rac', 'authors', ()): 'c7483a3bd89b183f',
    ('bipedal_walker', 'pdrac', 'paper', ()): 'bdfeed0adea4db9f',
    ('bipedal_walker', 'pdrac', 'authors', ()): '41c5d3cc00c4f2c1',
    ('bipedal_walker', 'pdrac', 'authors', (('window_off_by_one', False),)): '2da6a49dcfc1fd1e',
    ('bipedal_walker', 'ars', 'paper', ()): '55c1fc090e2a98ca',
    ('bipedal_walker', 'ars', 'authors', ()): '428dabe7574d6f6e',
    ('bipedal_walker', 'ppo_linear', 'paper', ()): '8ce7bd0561d72dc1',
    ('bipedal_walker', 'ppo_linear', 'authors', ()): '1623a3d1d71e369b',
    ('inverted_double_pendulum', 'rac', 'paper', ()): '39328eb318aafe77',
    ('inverted_double_pendulum', 'rac', 'authors', ()): 'e62572d1c72d68e8',
    ('inverted_double_pendulum', 'pdrac', 'paper', ()): '2da529eb1bc0460a',
    ('inverted_double_pendulum', 'pdrac', 'authors', ()): '71724caa4f3a1a06',
    ('inverted_double_pendulum', 'pdrac', 'authors', (('window_off_by_one', False),)): '644c18b2c47f5943',
    ('inverted_double_pendulum', 'ars', 'paper', ()): '08ad0037123eb272',
    ('inverted_double_pendulum', 'ars', 'authors', ()): '0ea0af679e10a39b',
    ('inverted_double_pendulum', 'ppo_linear', 'paper', ()): '84ddc55b6dfeba33',
    ('inverted_double_pendulum', 'ppo_linear', 'authors', ()): '5fd7690742840d74',
    ('inverted_pendulum', 'rac', 'paper', ()): 'd1edcb5b06dd5c87',
    ('inverted_pendulum', 'rac', 'authors', ()): '77702fd7db7abc0d',
    ('inverted_pendulum', 'pdrac', 'paper', ()): '89091b151bf14fc0',
    ('inverted_pendulum', 'pdrac', 'authors', ()): 'd2b1319faf442b08',
    ('inverted_pendulum', 'pdrac', 'authors', (('window_off_by_one', False),)): 'c3cb3ea7f304158c',
    ('inverted_pendulum', 'ars', 'paper', ()): '98886240df970124',
    ('inverted_pendulum', 'ars', 'authors', ()): '7d1707e0862dcc59',
    ('inverted_pendulum', 'ppo_linear', 'paper', ()): 'd7335e91a8e61678',
    ('inverted_pendulum', 'ppo_linear', 'authors', ()): 'addb96ceb01bc055',
    ('inverted_pendulum_swingup', 'rac', 'paper', ()): 'b558a39286e2aec6',
    ('inverted_pendulum_swingup', 'rac', 'authors', ()): '6e48a9317f3a8eb0',
    ('inverted_pendulum_swingup', 'pdrac', 'paper', ()): '1b43fbaf653df651',
    ('inverted_pendulum_swingup', 'pdrac', 'authors', ()): 'c4a7845a6c9c2f8f',
    ('inverted_pendulum_swingup', 'pdrac', 'authors', (('window_off_by_one', False),)): 'ed1e4e0d83781006',
    ('inverted_pendulum_swingup', 'ars', 'paper', ()): 'ffc6e83aa55cc380',
    ('inverted_pendulum_swingup', 'ars', 'authors', ()): '79ebd0ca2707bc0b',
    ('inverted_pendulum_swingup', 'ppo_linear', 'paper', ()): '8e635fbcb974d213',
    ('inverted_pendulum_swingup', 'ppo_linear', 'authors', ()): 'd637d5947c2750de',
    ('lunar_lander', 'rac', 'paper', ()): 'c35301782bc6781d',
    ('lunar_lander', 'rac', 'authors', ()): '4d8ec088cd4c64b8',
    ('lunar_lander', 'pdrac', 'paper', ()): '6090840f4efe83cc',
    ('lunar_lander', 'pdrac', 'authors', ()): 'f3a5dd756e09b5a0',
    ('lunar_lander', 'pdrac', 'authors', (('window_off_by_one', False),)): '9ed07e494cb7c81f',
    ('lunar_lander', 'ars', 'paper', ()): '74a84cd8a23be166',
    ('lunar_lander', 'ars', 'authors', ()): '9fdb7b2021aaa6ee',
    ('lunar_lander', 'ppo_linear', 'paper', ()): '9d43e252c425659e',
    ('lunar_lander', 'ppo_linear', 'authors', ()): '32b8dc3109414b30',
    ('mountain_car', 'rac', 'paper', ()): 'bbcdcef99a2b1ec1',
    ('mountain_car', 'rac', 'authors', ()): 'bbfb3e5b92038dc1',
    ('mountain_car', 'pdrac', 'paper', ()): '0c23ca1b7669176d',
    ('mountain_car', 'pdrac', 'authors', ()): '15b72d5c9d30031a',
    ('mountain_car', 'pdrac', 'authors', (('window_off_by_one', False),)): '9d0b6a6702cb57ad',
    ('mountain_car', 'ars', 'paper', ()): '4d7d6079087e70ab',
    ('mountain_car', 'ars', 'authors', ()): 'e97bbad86440274f',
    ('mountain_car', 'ppo_linear', 'paper', ()): 'd50e3df4e547d808',
    ('mountain_car', 'ppo_linear', 'authors', ()): 'e68bce03363d92de',
}


if __name__ == "__main__":
    from algorithms.problems import PROBLEMS

    for problem in sorted(PROBLEMS):
        for algo, preset, overrides in CASES:
            print(f"    ({problem!r}, {algo!r}, {preset!r}, {overrides!r}): "
                  f"{fingerprint(problem, algo, preset, overrides)!r},", flush=True)
