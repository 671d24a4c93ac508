"""A barrier given as one jax.numpy function, relative degree 2, on a nonlinear system.

A car-like robot with state ``(x, y, theta, v)`` (m, m, rad, m/s) and input ``(a, omega)``
(m/s^2, rad/s) drives past a rounded-square crate. The crate is one function ``h(x)``; its
gradient, and the Lie derivatives along the nonlinear dynamics that relative degree 2 needs,
come from JAX (``pip install 'cbfkit-book[ad]'``). ``tests/test_examples_issue24.py`` runs it.

    python examples/jax_barrier.py
"""
import jax.numpy as jnp
import numpy as np

import cbfkit
from cbfkit.autodiff import jax_system


def crate(x):                        # h >= 0 outside a 1.2 m x 0.8 m rounded square at (2, 0.1)
    return ((x[0] - 2.0) / 0.6) ** 4 + ((x[1] - 0.1) / 0.4) ** 4 - 1.0


car = jax_system("car", 4, 2, f=lambda x: jnp.array([x[3] * jnp.cos(x[2]), x[3] * jnp.sin(x[2]), 0.0, 0.0]),
                 g=lambda x: jnp.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]))
filt = cbfkit.make_safety_filter(car, [cbfkit.FunctionBarrier(crate, relative_degree=2)], alpha=2.0, alpha1=2.0)


GOAL = np.array([4.0, -0.25])


def nominal(t, x):                   # head for GOAL, speed min(1 m/s, distance / 1 s)
    d = GOAL - x[:2]
    turn = np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - x[2])))
    return np.array([2.0 * (min(1.0, float(np.hypot(*d))) - x[3]), 2.0 * turn])


run = cbfkit.simulate(car, cbfkit.filtered_controller(filt, nominal), np.array([0.0, -0.25, 0.0, 1.0]), 10.0, 0.02)
print(f"completed: {run.completed}; every sample safe (min h >= 0): {run.min_h >= 0}")
print(f"distance to the goal at t = 10 s: {np.hypot(*(run.x[-1, :2] - GOAL)):.2f} m")
