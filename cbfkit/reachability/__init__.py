"""Hamilton-Jacobi reachability: grids, HJ value functions and the safety filters built on them.

Paper A section 3.2 (eqs. 19-28, corrected in chapter 4).

:mod:`cbfkit.reachability.grid`     grids, interpolation, gradients, zero levels
:mod:`cbfkit.reachability.hj`       models, :func:`solve_avoid` (the HJI variational inequality, eq. 23), analytic values
:mod:`cbfkit.reachability.filters`  least-restrictive and value-function CBF filters, hand-made CBFs

Every public name of the three modules is importable from ``cbfkit.reachability``; JAX is
imported only when a value function is computed.
"""
from .grid import (GridSpec, interpolate, grid_gradient, zero_level_x1)
from .hj import (ACCURACIES, configure_jax, Model, double_integrator_model, dubins_system, dubins_model,
                 unicycle_model, ValueFunction, solve_avoid, double_integrator_value,
                 dubins_headon_escape_distance)
from .filters import (least_restrictive_controller, value_cbf_controller, handmade_cbf_controller,
                      heading_controller, disk_signed_distance)

__all__ = ['GridSpec', 'interpolate', 'grid_gradient', 'zero_level_x1', 'ACCURACIES', 'configure_jax',
           'Model', 'double_integrator_model', 'dubins_system', 'dubins_model', 'unicycle_model',
           'ValueFunction', 'solve_avoid', 'double_integrator_value', 'dubins_headon_escape_distance',
           'least_restrictive_controller', 'value_cbf_controller', 'handmade_cbf_controller',
           'heading_controller', 'disk_signed_distance']
