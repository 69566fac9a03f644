"""Step rules shared by the algorithms: the paper's plain steps, and the authors' Adam.

Every optimiser works in place on a flat float64 parameter vector and takes an *ascent* direction
(the gradient of the objective to maximise) and the step size of this call, so that a schedule is
the caller's business:   params <- params + lr * direction(grad).

``PlainStep``: direction = grad, the stochastic-approximation steps of Eqs. 4, 5 and 17-19.
``Adam``: the bias-corrected Adam of OpenAI Baselines' mpi_adam (paper/authors_code.md §1.4),
    m <- b1 m + (1 - b1) g,   v <- b2 v + (1 - b2) g^2,
    params <- params + lr * sqrt(1 - b2^t) / (1 - b1^t) * m / (sqrt(v) + eps)
(eps is added to sqrt(v), not to the bias-corrected sqrt(v_hat) as in torch.optim.Adam; with
eps = 0 the two agree exactly, which is what the test checks against torch).
"""
from __future__ import annotations

import numpy as np

OPTIMIZERS = ("sgd", "adam")
STEP_SIZE_FIELDS = ("alpha", "beta", "step_size", "noise")
"""Config fields named beside a divergence (those the algorithm has)."""


class RunDiverged(ArithmeticError):
    """A run's action or parameters stopped being finite: the step sizes are too large for the problem."""

    @classmethod
    def at(cls, samples: int, what: str, config) -> RunDiverged:
        sizes = ", ".join(f"{name}={getattr(config, name):g}" for name in STEP_SIZE_FIELDS
                          if hasattr(config, name))
        return cls(f"diverged at sample {samples}: non-finite {what} ({sizes})")


class PlainStep:
    """params <- params + lr * grad."""

    RETIRED_FIELDS = ("_buf",)
    """Scratch that older checkpoints still hold; see checkpoints.py's RETIRED_FIELDS."""

    def __init__(self, size: int) -> None:
        self.size = size

    def step(self, params: np.ndarray, grad: np.ndarray, lr: float) -> None:
        params += grad * lr

    def state(self) -> dict:
        """A plain step keeps no state: {}."""
        return {}

    def load_state(self, state: dict) -> None:
        """Nothing to load (``state`` is {})."""


class Adam:
    """Baselines-style Adam on an ascent direction (see the module docstring)."""

    RETIRED_FIELDS = ("_buf",)
    """Scratch that older checkpoints still hold; see checkpoints.py's RETIRED_FIELDS."""

    def __init__(self, size: int, beta1: float = 0.9, beta2: float = 0.999, eps: float = 1e-5) -> None:
        self.beta1, self.beta2, self.eps = beta1, beta2, eps
        self.m = np.zeros(size)
        self.v = np.zeros(size)
        self.t = 0

    def step(self, params: np.ndarray, grad: np.ndarray, lr: float) -> None:
        self.t += 1
        self.m *= self.beta1
        self.m += (1.0 - self.beta1) * grad
        self.v *= self.beta2
        self.v += (1.0 - self.beta2) * grad * grad
        scale = lr * np.sqrt(1.0 - self.beta2**self.t) / (1.0 - self.beta1**self.t)
        params += self.m / (np.sqrt(self.v) + self.eps) * scale

    def state(self) -> dict:
        """{"m": first moments, "v": second moments (the arrays themselves, shape (size,)), "t": steps taken}."""
        return {"m": self.m, "v": self.v, "t": self.t}

    def load_state(self, state: dict) -> None:
        """Copy ``state`` (the keys of ``state()``) in; the arrays keep their identity."""
        self.m[...], self.v[...], self.t = state["m"], state["v"], int(state["t"])


def make_optimizer(name: str, size: int, eps: float = 1e-5):
    """``sgd`` (plain steps) or ``adam``."""
    if name == "sgd":
        return PlainStep(size)
    if name == "adam":
        return Adam(size, eps=eps)
    raise ValueError(f"unknown optimizer {name!r}; valid optimizers: {', '.join(OPTIMIZERS)}")


def linear_decay(samples: int, total: int) -> float:
    """The authors' schedule multiplier m = max(1 - samples / total, 0)."""
    return max(1.0 - samples / total, 0.0)
