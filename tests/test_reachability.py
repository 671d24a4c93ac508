"""Tests for cbfkit.reachability (HJ value functions on small grids; closed-form checks)."""
import numpy as np
import pytest

pytest.importorskip("hj_reachability")

from cbfkit import reachability as R  # noqa: E402
from cbfkit.reachability import hj as RH  # noqa: E402  (its private cache counters)
from cbfkit.errors import CbfkitError  # noqa: E402
from cbfkit.qp import cbf_qp  # noqa: E402
from cbfkit.sim import simulate  # noqa: E402

R.configure_jax(True)

X_WALL, U_MAX = 1.0, 1.0


def _wall(N, accuracy="medium", d_max=0.0, gamma=0.0, horizon=3.0):
    spec = R.GridSpec((-2.0, -2.0), (2.0, 2.0), (N, N))
    X = spec.states()
    vf = R.solve_avoid(R.double_integrator_model(U_MAX, d_max), spec, X_WALL - X[..., 0], horizon,
                       accuracy=accuracy, gamma=gamma)
    return spec, X, vf


@pytest.fixture(scope="module")
def wall41():
    return _wall(41)


def test_wall_value_matches_closed_form(wall41):
    spec, X, vf = wall41
    exact = R.double_integrator_value(X, X_WALL, U_MAX)
    # ENO2: error O(dx^2); dx = 0.1 here
    assert np.max(np.abs(vf.values - exact)) < 0.01
    z = R.zero_level_x1(spec, vf.values)
    z_exact = X_WALL - np.maximum(spec.coordinate_vectors[1], 0) ** 2 / (2 * U_MAX)
    assert np.all(np.isfinite(z))
    assert np.max(np.abs(z - z_exact)) < 0.01
    assert vf.residual < 0.01          # converged
    assert np.all(vf.values <= vf.l + 1e-12)   # V <= l (J is a min that includes s = t)


def test_wall_error_shrinks_with_resolution(wall41):
    _, X21, vf21 = _wall(21)
    _, X41, vf41 = wall41
    e21 = np.max(np.abs(vf21.values - R.double_integrator_value(X21, X_WALL, U_MAX)))
    e41 = np.max(np.abs(vf41.values - R.double_integrator_value(X41, X_WALL, U_MAX)))
    assert e41 < 0.5 * e21


def test_wall_with_disturbance_closed_form():
    # braking at u_max - d_max = 0.75 takes up to 2 / 0.75 = 2.7 s: horizon 4 s
    spec, X, vf = _wall(41, d_max=0.25, horizon=4.0)
    exact = R.double_integrator_value(X, X_WALL, U_MAX, 0.25)
    assert vf.residual < 0.01
    # the grid's edge nodes carry the extrapolation boundary condition: compare inside them
    assert np.max(np.abs(vf.values - exact)[1:-1, 1:-1]) < 0.02
    z = R.zero_level_x1(spec, vf.values)
    z_exact = X_WALL - np.maximum(spec.coordinate_vectors[1], 0) ** 2 / (2 * 0.75)
    assert np.max(np.abs(z - z_exact)) < 0.03
    undisturbed = R.double_integrator_value(X, X_WALL, U_MAX)
    assert np.max(np.abs(vf.values - undisturbed)) > 0.3      # the disturbance matters


def test_cbvf_has_the_same_zero_superlevel_set(wall41):
    spec, X, vf = wall41
    _, _, cb = _wall(41, gamma=1.0)
    exact = R.double_integrator_value(X, X_WALL, U_MAX)
    # the discounted value is steep on the unsafe side (it grows like e^{gamma |t|}), so its grid
    # error near the zero level is larger: compare the signs away from the boundary
    away = np.abs(exact) > 0.25
    assert np.array_equal(vf.values[away] >= 0, cb.values[away] >= 0)
    neg = exact < -0.25
    assert np.all(cb.values[neg] <= vf.values[neg] + 1e-9)   # e^{gamma (s - t)} l <= l where l < 0
    assert np.min(cb.values - vf.values) < -1.0


def test_first_order_scheme_error_is_order_dx():
    spec, X, vf = _wall(21, accuracy="low")
    e = np.max(np.abs(vf.values - R.double_integrator_value(X, X_WALL, U_MAX)))
    dx = spec.spacings[0]
    assert 0.1 * dx < e < 2 * dx


def test_interpolate_matches_hj_and_is_exact_for_affine():
    import jax.numpy as jnp

    spec = R.GridSpec((-1.0, 0.0, -np.pi), (2.0, 1.0, np.pi), (7, 6, 8), periodic_dims=(2,))
    rng = np.random.default_rng(0)
    vals = rng.normal(size=spec.shape)
    grid = spec.to_hj()
    for c, g in zip(spec.coordinate_vectors, grid.coordinate_vectors):
        assert np.allclose(c, np.asarray(g))
    pts = np.column_stack([rng.uniform(-1, 2, 50), rng.uniform(0, 1, 50), rng.uniform(-7, 7, 50)])
    ours = R.interpolate(spec, vals, pts)
    theirs = np.array([float(grid.interpolate(jnp.asarray(vals), jnp.asarray(p))) for p in pts[:3]])
    assert np.allclose(ours[:3], theirs, atol=1e-10)
    X = spec.states()
    aff = 2 * X[..., 0] - 3 * X[..., 1] + 0.5
    assert np.allclose(R.interpolate(spec, aff, pts), 2 * pts[:, 0] - 3 * pts[:, 1] + 0.5, atol=1e-12)
    # periodic: theta and theta + 2 pi agree
    shifted = pts.copy(); shifted[:, 2] += 2 * np.pi
    assert np.allclose(R.interpolate(spec, vals, shifted), ours, atol=1e-10)


def test_gradient_of_quadratic():
    spec = R.GridSpec((-1.0, -1.0), (1.0, 1.0), (41, 41))
    X = spec.states()
    g = R.grid_gradient(spec, X[..., 0] ** 2 + 3 * X[..., 1])
    inner = (slice(1, -1), slice(1, -1))
    assert np.allclose(g[inner][..., 0], 2 * X[inner][..., 0], atol=1e-12)
    assert np.allclose(g[..., 1], 3.0, atol=1e-12)


@pytest.mark.parametrize("kwargs", [
    dict(lo=(0.0, 0.0), hi=(1.0, 0.0), shape=(10, 10)),      # lo == hi
    dict(lo=(0.0, 0.0), hi=(1.0, -1.0), shape=(10, 10)),     # lo > hi
    dict(lo=(0.0, 0.0), hi=(1.0, 1.0), shape=(10, 4)),       # too few nodes
    dict(lo=(0.0, 0.0), hi=(1.0, 1.0), shape=(10,)),         # wrong length
    dict(lo=(0.0, 0.0), hi=(1.0, 1.0, 1.0), shape=(10, 10)),
    dict(lo=(0.0, 0.0), hi=(1.0, 1.0), shape=(10, 10.5)),    # not an integer
    dict(lo=(0.0, np.nan), hi=(1.0, 1.0), shape=(10, 10)),
    dict(lo=(0.0, 0.0), hi=(1.0, 1.0), shape=(10, 10), periodic_dims=(2,)),
])
def test_bad_grids_raise(kwargs):
    with pytest.raises(CbfkitError):
        R.GridSpec(**kwargs)


def test_bad_solver_inputs_raise():
    spec = R.GridSpec((-2.0, -2.0), (2.0, 2.0), (11, 11))
    m = R.double_integrator_model(1.0)
    l = np.zeros(spec.shape)
    with pytest.raises(CbfkitError, match="grid shape"):
        R.solve_avoid(m, spec, np.zeros((11, 10)), 1.0)
    bad = l.copy(); bad[0, 0] = np.nan
    with pytest.raises(CbfkitError, match="finite"):
        R.solve_avoid(m, spec, bad, 1.0)
    with pytest.raises(CbfkitError, match="horizon"):
        R.solve_avoid(m, spec, l, 0.0)
    with pytest.raises(CbfkitError, match="check_dt"):
        R.solve_avoid(m, spec, l, 1.0, check_dt=1.0)
    with pytest.raises(CbfkitError, match="accuracy"):
        R.solve_avoid(m, spec, l, 1.0, accuracy="ultra")
    with pytest.raises(CbfkitError, match="gamma"):
        R.solve_avoid(m, spec, l, 1.0, gamma=-1.0)
    with pytest.raises(CbfkitError, match="d_max"):
        R.double_integrator_model(1.0, 1.0)
    with pytest.raises(CbfkitError, match="u_max"):
        R.double_integrator_model(0.0)
    with pytest.raises(CbfkitError, match="w_max"):
        R.dubins_model(1.0, -1.0)
    with pytest.raises(CbfkitError, match="v_min"):
        R.unicycle_model(1.0, 0.0)
    with pytest.raises(CbfkitError, match="outside the grid"):
        R.interpolate(spec, l, np.array([2.5, 0.0]))


def test_scalar_box_qp_against_brute_force():
    """The scalar box QP: ``cbf_qp(..., method="enumerate")`` with one control."""
    rng = np.random.default_rng(1)
    grid = np.linspace(-1, 1, 20001)
    for _ in range(300):
        u_ref, a, b = rng.normal(size=3) * np.array([1.0, 1.0, 0.7])
        if rng.random() < 0.1:
            a = 0.0
        r = cbf_qp(np.array([u_ref]), np.array([[a]]), np.array([b]), -1.0, 1.0, method="enumerate")
        u, status = (None if r.u is None else float(r.u[0])), r.status
        feas = grid[a * grid >= b]
        if feas.size == 0:
            assert status == "infeasible" or abs(a) * 1e-4 > 0  # brute grid may miss a tiny interval
            continue
        assert status == "optimal"
        assert a * u >= b - 1e-9 and -1 - 1e-12 <= u <= 1 + 1e-12
        assert (u - u_ref) ** 2 <= np.min((feas - u_ref) ** 2) + 1e-6


@pytest.fixture(scope="module")
def dubins_coarse():
    spec = R.GridSpec((-3.0, -3.0, -np.pi), (3.0, 3.0, np.pi), (31, 31, 24), periodic_dims=(2,))
    X = spec.states()
    m = R.dubins_model(1.0, 1.0)
    return m, spec, X, R.solve_avoid(m, spec, R.disk_signed_distance(X, (0, 0), 0.5), 3.0, accuracy="low")


def test_dubins_viability_kernel_strictly_inside_handmade_safe_set(dubins_coarse):
    m, spec, X, vf = dubins_coarse
    h = X[..., 0] ** 2 + X[..., 1] ** 2 - 0.25
    assert np.all(vf.values[h < 0] < 0)                  # V <= l
    assert np.any((h >= 0) & (vf.values < 0))            # hand-made safe set is too big
    # a state on the obstacle boundary heading into it cannot be saved
    assert float(vf.value(np.array([-0.55, 0.0, 0.0]))) < 0
    # head-on escape distance sqrt(r^2 + 2 r R): safe well beyond it, unsafe well inside
    d_star = R.dubins_headon_escape_distance(0.5, 1.0)
    assert float(vf.value(np.array([-(d_star + 0.4), 0.0, 0.0]))) > 0
    assert float(vf.value(np.array([-(d_star - 0.3), 0.0, 0.0]))) < 0


def test_unicycle_that_can_stop_keeps_everything_outside_the_obstacle():
    spec = R.GridSpec((-3.0, -3.0, -np.pi), (3.0, 3.0, np.pi), (21, 21, 12), periodic_dims=(2,))
    X = spec.states()
    l = R.disk_signed_distance(X, (0, 0), 0.5)
    vf = R.solve_avoid(R.unicycle_model(0.0, 1.0, 1.0), spec, l, 2.0, accuracy="low")
    assert np.max(np.abs(vf.values - l)) < 1e-9


def test_filters_on_dubins(dubins_coarse):
    m, spec, X, vf = dubins_coarse
    nom = R.heading_controller((2.5, 0.0), 2.0, 1.0)
    x0 = np.array([-2.5, -0.1, 0.0])
    stop = lambda t, x: np.hypot(x[0] - 2.5, x[1]) < 0.2 or np.max(np.abs(x[:2])) > 2.8
    res = simulate(m.system, R.value_cbf_controller(vf, m, nom, 1.0), x0, 8.0, 0.05, stop=stop,
                   on_failure="stop")
    assert res.completed and np.min(R.disk_signed_distance(res.x, (0, 0), 0.5)) > 0
    res = simulate(m.system, R.least_restrictive_controller(vf, m, nom, 0.1), x0, 8.0, 0.05, stop=stop)
    assert np.min(R.disk_signed_distance(res.x, (0, 0), 0.5)) > 0
    hand = simulate(m.system, R.handmade_cbf_controller(m, (0, 0), 0.5, nom, 5.0), x0, 8.0, 0.05,
                    stop=stop, on_failure="stop")
    assert not hand.completed and hand.status == hand.step_status[-1] == "infeasible"
    assert float(vf.value(hand.x[-1])) < 0 < R.disk_signed_distance(hand.x[-1], (0, 0), 0.5)


# --------------------------------------------------------------------------- compiled once, reused
def _direct_hj(model, spec, l, horizon, check_dt=0.5, accuracy="medium", gamma=0.0):
    """hj_reachability.solve called as before the cache: l closed over, a new jit per call."""
    import hj_reachability as hj
    import jax.numpy as jnp

    lj = jnp.asarray(l)
    dyn = RH._discounted(model.hj_dynamics, gamma) if gamma > 0 else model.hj_dynamics
    settings = hj.SolverSettings.with_accuracy(accuracy, value_postprocessor=lambda t, v: jnp.minimum(v, lj))
    times = jnp.array([0.0, -(horizon - check_dt), -horizon])
    return np.asarray(hj.solve(settings, dyn, spec.to_hj(), times, lj, progress_bar=False))


@pytest.mark.parametrize("case", ["di", "di_disturbed_cbvf", "dubins", "unicycle"])
def test_cached_solver_is_bit_identical_to_direct_hj(case):
    if case.startswith("di"):
        dist = case != "di"
        model = R.double_integrator_model(U_MAX, 0.3 if dist else 0.0)
        spec = R.GridSpec((-2.0, -2.0), (2.0, 2.0), (21, 21))
        l, kw = X_WALL - spec.states()[..., 0], ({"gamma": 0.5} if dist else {})
    elif case == "dubins":
        model = R.dubins_model(1.0, 1.0)
        spec = R.GridSpec((-3.0, -3.0, -np.pi), (3.0, 3.0, np.pi), (15, 15, 12), periodic_dims=(2,))
        l, kw = R.disk_signed_distance(spec.states(), (0, 0), 0.5), {"accuracy": "low"}
    else:
        model = R.unicycle_model(0.0, 1.0, 1.0)
        spec = R.GridSpec((-3.0, -3.0, -np.pi), (3.0, 3.0, np.pi), (15, 15, 12), periodic_dims=(2,))
        l, kw = R.disk_signed_distance(spec.states(), (0, 0), 0.5), {"accuracy": "high"}
    vf = R.solve_avoid(model, spec, l, 2.0, **kw)
    ref = _direct_hj(model, spec, l, 2.0, **kw)
    assert np.array_equal(vf.values, ref[-1])
    assert vf.residual == float(np.max(np.abs(ref[-1] - ref[-2])))


def test_second_solve_on_the_same_grid_does_not_recompile():
    spec = R.GridSpec((-2.0, -2.0), (2.0, 2.0), (17, 17))
    X = spec.states()
    R.solve_avoid(R.double_integrator_model(U_MAX), spec, X_WALL - X[..., 0], 2.0)
    n = RH.AVOID_TRACES[0]
    # another target, horizon and check_dt, and a new Model object with the same parameters
    vf = R.solve_avoid(R.double_integrator_model(U_MAX), spec, 0.5 - X[..., 0], 2.5, check_dt=0.25)
    assert RH.AVOID_TRACES[0] == n
    assert np.array_equal(vf.values, _direct_hj(R.double_integrator_model(U_MAX), spec, 0.5 - X[..., 0],
                                                2.5, check_dt=0.25)[-1])
    # other dynamics parameters or another grid compile again
    R.solve_avoid(R.double_integrator_model(2.0 * U_MAX), spec, X_WALL - X[..., 0], 2.0)
    assert RH.AVOID_TRACES[0] == n + 1
    R.solve_avoid(R.double_integrator_model(U_MAX), R.GridSpec((-2.0, -2.0), (2.0, 2.0), (19, 17)),
                  X_WALL - R.GridSpec((-2.0, -2.0), (2.0, 2.0), (19, 17)).states()[..., 0], 2.0)
    assert RH.AVOID_TRACES[0] == n + 2
