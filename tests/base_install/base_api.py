"""The top-level API on the base install (numpy, scipy, DAQP): run by tests/test_install.py
with ``sitecustomize.py`` (this folder) on PYTHONPATH (and ``--errors``: the calls that need
cvxpy) and without it; prints one JSON object
whose numbers are float.hex strings, so the two runs can be compared bit for bit."""
import json
import sys

import numpy as np

import cbfkit

out = {}


def hexes(a):
    return [float(v).hex() for v in np.ravel(np.asarray(a, dtype=float))]


# closed form, relative degree 1 (one disk)
si = cbfkit.single_integrator(2)
filt = cbfkit.make_safety_filter(si, [cbfkit.disk((1.0, 0.0), 0.5)], alpha=1.0)
res, h = filt(np.zeros(2), np.array([1.0, 0.0]))
out["closed_form"] = [res.status, res.method, hexes(res.u), hexes(h)]
# DAQP: three barriers and input bounds (method="daqp": auto takes the planar closed form for m = 2)
filt3 = cbfkit.make_safety_filter(si, [cbfkit.disk((1.0, 0.0), 0.5), cbfkit.disk((0.6, 0.7), 0.3),
                                      cbfkit.ellipse((0.5, -0.8), (0.4, 0.2), 0.3)],
                                  u_min=-0.8, u_max=0.8, method="daqp")
res3, h3 = filt3(np.array([0.1, 0.05]), np.array([1.0, 0.3]))
out["daqp"] = [res3.status, res3.method, hexes(res3.u), hexes(h3)]
# batched filter on a grid of states
X = np.stack(np.meshgrid(np.linspace(-1, 0.4, 5), np.linspace(-0.5, 0.5, 5)), -1).reshape(-1, 2)
fb, hb = filt.batch(X, np.tile([1.0, 0.0], (len(X), 1)))
out["batch"] = [hexes(fb.u), hexes(hb)]
# relative degree 2: double integrator, and a unicycle through its look-ahead point
di = cbfkit.double_integrator()
f2 = cbfkit.make_safety_filter(di, [cbfkit.disk((1.0, 0.0), 0.5, relative_degree=2)], alpha=1.0, alpha1=2.0)
r2, h2 = f2(np.array([0.0, 0.0, 0.5, 0.0]), np.array([1.0, 0.0]))
out["double_integrator"] = [r2.status, hexes(r2.u), hexes(h2)]
# closed loop
run = cbfkit.simulate(si, cbfkit.filtered_controller(filt, lambda t, x: np.array([1.0, 0.0])),
                      np.zeros(2), 5.0, 0.05)
out["simulate"] = [run.status, run.steps, hexes(run.x[-1]), float(run.min_h).hex()]
# the closed-form CLF-CBF QP (paper A eqs. 34-50)
sol = cbfkit.clf_cbf_qp(1.0, np.array([1.0, 0.5]), 0.5, 0.2, np.array([-0.3, 1.0]), -0.1, 10.0)
out["clf_cbf"] = [hexes(sol.u)]
# paths that need an extra (with --errors): one named error each
errors = {}
for name, call in [] if "--errors" not in sys.argv else [("method='cvxpy'", lambda: cbfkit.make_safety_filter(si, [cbfkit.disk((1.0, 0.0), 0.5)],
                                                                       method="cvxpy")(np.zeros(2), np.ones(2))),
                   ("cbf_qp method='cvxpy'", lambda: cbfkit.cbf_qp(np.ones(2), np.ones((1, 2)), np.zeros(1),
                                                                  method="cvxpy")),
                   ("solver='CLARABEL'", lambda: cbfkit.cbf_qp(np.ones(3), np.eye(3), np.full(3, 2.0),
                                                              solver="CLARABEL"))]:
    try:
        call()
        errors[name] = None
    except ImportError as e:
        errors[name] = [type(e).__name__, isinstance(e, cbfkit.CbfkitError), str(e)]
out["errors"] = errors
out["heavy_loaded"] = sorted(m for m in ("cvxpy", "casadi", "jax", "mujoco", "matplotlib") if m in sys.modules)
print(json.dumps(out))
