"""Chapter 2, coding exercise: paper B's discrete double integrator by hand."""
import numpy as np


def zoh_double_integrator(dt):
    """``A_d (4, 4)``, ``B_d (4, 2)`` of ``x_{k+1} = A_d x_k + B_d u_k``.

    State ``x = (x, y, vx, vy)`` (m, m/s), input held over each step of ``dt``
    seconds: ``p_{k+1} = p_k + dt v_k + dt^2/2 u_k``, ``v_{k+1} = v_k + dt u_k``
    (paper B eqs. 1-2, discretised).
    """
    I, Z = np.eye(2), np.zeros((2, 2))
    A_d = np.block([[I, dt * I], [Z, I]])
    B_d = np.vstack([0.5 * dt**2 * I, dt * I])
    return A_d, B_d


def shifted_step(x, u, shift, dt):
    """One step from the state moved by ``shift (2,)`` (m), moved back.

    Returns ``A_d (x + (shift, 0)) + B_d u - (shift, 0)``; it equals
    ``A_d x + B_d u`` exactly when a position offset is a fixed point of
    ``A_d`` (chapter 2, exercise 1).
    """
    A_d, B_d = zoh_double_integrator(dt)
    s = np.concatenate([np.asarray(shift, dtype=float), np.zeros(2)])
    x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    return A_d @ (x + s) + B_d @ u - s
