"""The evaluation-protocol finding: a perfect policy reads ~928, not 1000, under the authors' RAC/PPO tests."""
from eval_protocol import authors_test_generator, simulate


def test_the_generator_carries_a_partial_episode_into_the_next_test():
    generator = authors_test_generator()
    assert next(generator) == [1000.0] * 6       # 5 episodes, then on to step 6144 (a multiple of 2048)
    second = next(generator)
    assert second[0] == 856.0                    # 144 steps of the 7th episode were zeroed away
    assert second[1:] == [1000.0] * (len(second) - 1)


def test_perfect_policy_scores_under_each_scheme():
    rac = simulate("rac")
    assert 915.0 < rac[-1] < 940.0 and 915.0 < rac[len(rac) // 2:].mean() < 940.0
    assert 915.0 < simulate("ppo_linear")[len(rac) // 2:].mean() < 940.0
    for scheme in ("pdrac", "ars", "ours"):
        assert set(simulate(scheme, training_samples=200_000)) == {1000.0}
