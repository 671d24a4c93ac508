"""The one status vocabulary of cbfkit: what a solve returned and how a run ended.

Every result type in the library carries one of these strings, and nothing else, in its
``status`` field; details (the back end's own code, a retry count, where a run stopped) go in a
separate ``message``.

Per solve (a QP, one MPC step):

==================  ===============================================================
``"optimal"``       solved; the point satisfies every constraint to a tolerance
                    relative to that constraint (see :func:`cbfkit.qp.satisfies_rows`)
``"optimal_inaccurate"``  the back end's own "inaccurate" verdict; the point is kept but
                    is not certified to the relative tolerance
``"infeasible"``    the constraints were certified incompatible; no point is returned
``"solver_error"``  the back end failed without a certificate (iteration limit,
                    numerical trouble, a point that violates a row); no point is returned
==================  ===============================================================

Per run (a trajectory):

==================  ===============================================================
``"completed"``     the run reached its end condition: ``t_end`` for a plain
                    simulation, the goal for a goal-seeking run (MPC, HOCBF)
``"max_steps"``     a goal-seeking run used its step limit without reaching the goal
``"infeasible"``    a solve was certified infeasible and ended the run
``"solver_error"``  a solve failed without a certificate and ended the run
==================  ===============================================================
"""
from __future__ import annotations

OPTIMAL = "optimal"
INACCURATE = "optimal_inaccurate"
INFEASIBLE = "infeasible"
SOLVER_ERROR = "solver_error"
SOLVE_STATUSES = (OPTIMAL, INACCURATE, INFEASIBLE, SOLVER_ERROR)

COMPLETED = "completed"
MAX_STEPS = "max_steps"
RUN_STATUSES = (COMPLETED, MAX_STEPS, INFEASIBLE, SOLVER_ERROR)

__all__ = ["OPTIMAL", "INACCURATE", "INFEASIBLE", "SOLVER_ERROR", "SOLVE_STATUSES",
           "COMPLETED", "MAX_STEPS", "RUN_STATUSES"]
