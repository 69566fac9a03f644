"""Table I: hyper-parameter presets, kept apart from the algorithm code as plain data.

A preset maps an algorithm to its hyper-parameters for each problem family (``gym`` for the Box2D /
classic-control problems, ``bullet`` for the pendulums); experiment.py turns them into the
algorithm's typed config and applies command-line overrides on top.

``paper``: Table I as printed (plain step sizes, gamma 0.99, sigma 1.0 from Sec. V-B, raw rewards),
identical for both families. The ``authors`` preset (what the released code runs) is issue 3.
"""
from __future__ import annotations

_TABLE_I = {
    "rac": {"alpha": 3e-4, "beta": 3e-5, "gamma": 0.99, "sigma": 1.0},
    "pdrac": {"alpha": 3e-4, "beta": 3e-5, "gamma": 0.99, "sigma": 1.0, "rho": 0.95, "K": 5},
}

PRESETS: dict[str, dict[str, dict[str, dict]]] = {
    "paper": {"gym": _TABLE_I, "bullet": _TABLE_I},
}
"""PRESETS[preset][family][algorithm] -> hyper-parameter values."""
