"""Running experiments (Sec. V-C): one run as a pure function of its spec (experiment.py: train, test every
eval_every samples, pause and resume), its run folder (folders.py: curve.csv, policy.npz, run.json with digests),
its checkpoints, the budgets a sweep runs at (profiles.py: smoke ... claims), many runs in a pool or on Ray with time
boxes (batch.py) and the repository's paths. Imports the algorithms wing only."""
