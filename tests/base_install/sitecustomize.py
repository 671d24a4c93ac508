"""The base install of cbfkit-book, simulated in a full environment (tests/test_install.py).

Put this folder first on ``PYTHONPATH``: Python imports this module at start-up, and from
then on every top-level module that is neither in the standard library nor in the base
install (numpy, scipy, daqp and cbfkit itself) is unimportable, as in an environment made by
``pip install cbfkit-book``: cvxpy, casadi, jax, mujoco, matplotlib and everything else raise
``ModuleNotFoundError``. ``CBFKIT_BLOCKED_LOG`` (a file name), if set, receives the name of
each blocked import attempt, one a line.
"""
import os
import sys

ALLOWED = frozenset({"numpy", "scipy", "daqp", "cbfkit"})


class _BaseInstallOnly:
    """A meta-path finder that refuses every top-level module outside the base install."""

    @staticmethod
    def find_spec(name, path=None, target=None):
        top = name.partition(".")[0]
        if (top in ALLOWED or top in sys.stdlib_module_names or top in sys.builtin_module_names
                or top.startswith("_sysconfigdata")):       # sysconfig's build data (standard library)
            return None                      # the ordinary finders decide
        log = os.environ.get("CBFKIT_BLOCKED_LOG")
        if log:
            with open(log, "a") as f:
                f.write(top + "\n")
        raise ModuleNotFoundError(f"No module named {name!r} (blocked: not in the base install)", name=name)


sys.meta_path.insert(0, _BaseInstallOnly())
