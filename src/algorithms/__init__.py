"""The algorithms and the problems they learn (Secs. II-V): the linear Gaussian policy (Eq. 22) and its state
normaliser, the critic (Fig. 2, Eqs. 3-4), the optimisers, the step-wise actor-critic loop, RAC (Eq. 5), PD-RAC
(Eqs. 17-19, Algorithm 1), ARS and PPO-Linear; their compiled path (compiled.py and its numba kernels.py, tested
against this plain numpy); the six problems (Sec. V-A), each algorithm's hyper-parameter presets per problem
(presets.py) and the ids and display names of both (names.py). Nothing here touches files, command lines or
processes: arrays and a Generator in, arrays out. Imports nothing from the runs or analysis wings."""
