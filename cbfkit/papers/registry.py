"""Registry of reproducible experiments, run by ``python -m cbfkit reproduce NAME``.

Each entry maps a name to ``"module:function"``. The function takes keyword arguments
(``save_trajectories``: ``None``, a folder name or a
:class:`~cbfkit.papers.output.TrajectoryDir`) and returns a list of JSON-serialisable
dicts, one per table row. Only the experiments in :data:`TRAJECTORIES` write trajectory
files; the others reject ``save_trajectories``. Modules are imported lazily so ``--help``
stays fast.
"""
from __future__ import annotations

import importlib
from typing import Callable

REGISTRY: dict[str, tuple[str, str]] = {
    "basics": ("cbfkit.papers.chapters.basics:rows",
               "Chapter 1: single integrator past a disk, min h for several alpha"),
    "robustness": ("cbfkit.papers.chapters.robustness:rows",
                   "Chapter 10: disturbance, noise, sampling and input bounds vs the CBF-QP guarantee"),
    "lian": ("cbfkit.papers.lian2024.audit:rows",
             "Paper B Tables I-IV reproduced (published formulation) with clearance audit"),
    "lian-corrected": ("cbfkit.papers.lian2024.corrected:rows",
                       "Paper B scenarios with a discrete-time CBF MPC and a HOCBF CBF-QP"),
    "kkt": ("cbfkit.papers.chapters.kkt:rows",
            "Paper A eqs. 34-50: closed-form CLF-CBF QP checked against cvxpy"),
    "amertet": ("cbfkit.papers.amertet2025.experiments:rows",
                "Paper A Tables 1-2: CBF-QP vs RRT vs adaptive MPC on unicycle robots"),
}

#: Experiments that write one CSV per run with ``--save-trajectories``.
TRAJECTORIES = frozenset({"basics", "lian", "lian-corrected", "amertet"})


def get(name: str) -> Callable[..., list[dict]]:
    """The row function of experiment ``name`` (raises ``KeyError`` listing the names)."""
    if name not in REGISTRY:
        raise KeyError(f"unknown experiment {name!r}; choose one of: {', '.join(sorted(REGISTRY))}")
    mod, fun = REGISTRY[name][0].split(":")
    return getattr(importlib.import_module(mod), fun)
