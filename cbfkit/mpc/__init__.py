"""Model predictive control with control barrier functions.

:mod:`cbfkit.mpc.dcbf`
    discrete-time CBF MPC (DCBF) for the double integrator with predicted disc obstacles:
    built once and warm-started (CasADi/IPOPT, extra ``mpc``), a real-time condensed-QP path
:mod:`cbfkit.mpc.adaptive`
    adaptive (re-linearised) MPC for the look-ahead unicycle, a baseline

Import the module you need (``from cbfkit.mpc import dcbf``); importing this package loads
neither (and so no CasADi).
"""
