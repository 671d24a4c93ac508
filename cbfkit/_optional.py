"""Optional dependencies: which extra of ``cbfkit-book`` brings which module, and the one
error a missing one raises.

``pip install cbfkit-book`` installs numpy, scipy and DAQP only: ``import cbfkit``, its
top-level API (closed form and DAQP) and the command line's ``list``, ``claims --help``,
``reproduce basics`` / ``robustness`` need nothing else. Every other dependency is imported
where it is used, through :func:`require`, so a missing one is reported at its first use as one
line naming the extra to install (:class:`~cbfkit.errors.MissingExtraError`).
"""
from __future__ import annotations

import importlib
import sys
from types import ModuleType

from .errors import MissingExtraError

#: extra of cbfkit-book -> what it is for (pyproject.toml's [project.optional-dependencies])
EXTRAS = {
    "cvxpy": "the cvxpy back end of the CBF-QP (method='cvxpy', solver=...) and the cross-checks (cvxpy, OSQP, Clarabel)",
    "ad": "barriers differentiated automatically (JAX)",
    "reach": "Hamilton-Jacobi reachability (hj-reachability, JAX)",
    "mpc": "paper B's MPC-DC / MPC-CBF and the discrete-time CBF MPC (CasADi 3.6.5)",
    "physics": "the MuJoCo differential-drive robot (cbfkit.physics)",
    "plot": "figures and animations (matplotlib, imageio-ffmpeg)",
    "control": "LQR nominal controllers and step-response metrics (python-control)",
    "sympy": "the symbolic KKT and equilibrium derivations (sympy)",
    "claims": "the claims ledger (PyYAML)",
    "certify": "the randomized safety campaign on worker processes or a Dask cluster (joblib, Dask)",
}

#: pip name of the modules whose import name differs
_PIP = {"yaml": "pyyaml", "hj_reachability": "hj-reachability", "imageio_ffmpeg": "imageio-ffmpeg",
        "PIL": "pillow", "distributed": "dask[distributed]", "control": "control"}


def require(module: str, extra: str, purpose: str = "") -> ModuleType:
    """``importlib.import_module(module)``, or :class:`~cbfkit.errors.MissingExtraError` if its
    top-level package is not installed, naming ``extra`` (a key of :data:`EXTRAS`).

    ``purpose`` says what needs it (e.g. ``"method='cvxpy'"``; default: the calling module's
    name). An ``ImportError`` raised inside an installed package (a broken installation)
    propagates unchanged.

    >>> require("math", "cvxpy").sqrt(4.0)
    2.0
    """
    if extra not in EXTRAS:
        raise KeyError(f"unknown extra {extra!r}; one of {sorted(EXTRAS)}")
    try:
        return importlib.import_module(module)
    except ImportError as e:
        top = module.partition(".")[0]
        if e.name is None or e.name.partition(".")[0] != top:
            raise                                  # installed, but something inside it is missing
        who = purpose or sys._getframe(1).f_globals.get("__name__", "cbfkit")
        err = MissingExtraError(f"{who} needs {_PIP.get(top, top)}, which is not installed: "
                                f"pip install 'cbfkit-book[{extra}]'")
        err.name = top
        raise err from None
