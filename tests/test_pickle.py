"""Systems, barriers, class-K functions, filters and controllers pickle (issue 24).

Everything the library builds is a module-level callable or a small frozen dataclass (the
unicycle controllers of :mod:`cbfkit.wmr` pickle as the factory call that made them,
:class:`cbfkit._util.Rebuilt`; the multi-robot controller is a dataclass), so a filter goes to worker processes: each object survives
``pickle`` and the round-tripped filter gives the same bits on a batch of states, per call
and batched; a filter shipped to a ``concurrent.futures.ProcessPoolExecutor`` (spawn) worker
and to a Dask ``LocalCluster`` worker process gives the same bits back. A barrier built from
lambdas does not pickle with ``pickle`` (its docstring says so); through cloudpickle (Dask's
fallback) it does.
"""
from __future__ import annotations

import concurrent.futures as cf
import functools
import multiprocessing as mp
import operator
import pickle

import numpy as np
import pytest

import cbfkit
from cbfkit import multi_agent, wmr
from cbfkit.barriers import FunctionBarrier, QuadraticBarrier
from cbfkit.qp import as_alpha, linear_alpha


# --------------------------------------------------------------------------- module-level user code
def speed_limit(x):
    """h = 1 - |v|^2 on the double integrator (relative degree 1)."""
    return 1.0 - x[2] ** 2 - x[3] ** 2


def speed_limit_grad(x):
    return np.array([0.0, 0.0, -2.0 * x[2], -2.0 * x[3]])


def cubic_alpha(h):
    """An extended class-K function of the user's: h + h^3."""
    h = np.asarray(h, dtype=float)
    return h + h ** 3


def forward(t, x):
    """Nominal law: 1 m/s along x."""
    return np.array([1.0, 0.0])


# --------------------------------------------------------------------------- what is compared
def result_bits(res, h) -> tuple:
    """Every field of a FilterResult and the barrier values, as bytes (NaN-safe, bit for bit)."""
    u = None if res.u is None else np.asarray(res.u, float).tobytes()
    return (res.status, res.method, res.retries, res.message, u, np.asarray(res.active).tobytes(),
            np.asarray(res.multipliers, float).tobytes(), np.asarray(h, float).tobytes())


def batch_bits(fb, h) -> tuple:
    return (fb.u.tobytes(), fb.status.tolist(), fb.active.tobytes(), fb.multipliers.tobytes(),
            fb.method.tolist(), fb.retries.tolist(), np.asarray(h).tobytes())


def _states(n: int, k: int = 64, seed: int = 7) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.5, 1.5, (k, n))


def _u_ref(m: int, k: int = 64, seed: int = 8) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (k, m))


def evaluate(filt, X, U) -> list:
    """Per-call results on every state, as bits (runs in the workers too)."""
    return [result_bits(*filt(x, u)) for x, u in zip(X, U)]


def evaluate_batch(filt, X, U) -> tuple:
    return batch_bits(*filt.batch(X, U))


# --------------------------------------------------------------------------- the objects
def _filters() -> dict:
    si, di = cbfkit.single_integrator(2), cbfkit.double_integrator()
    d1, d2 = cbfkit.disk((1.0, 0.0), 0.5), cbfkit.disk((0.2, 0.9), 0.3)
    el = cbfkit.ellipse((-0.6, -0.7), (0.5, 0.25), 0.4)
    return {
        "closed form": cbfkit.make_safety_filter(si, [d1], alpha=1.0),
        "daqp, bounds": cbfkit.make_safety_filter(si, [d1, d2, el], alpha=2.0, u_min=-0.8, u_max=0.8),
        "class-K callable": cbfkit.make_safety_filter(si, [d1, el], alpha=cubic_alpha),
        "robust": cbfkit.make_safety_filter(si, [d1, d2], disturbance_bound=0.05),
        "sampled-data": cbfkit.make_safety_filter(si, [d1, el], alpha=cubic_alpha, sample_time=0.05),
        "relative degree 2": cbfkit.make_safety_filter(di, [cbfkit.disk((1.0, 0.0), 0.5, relative_degree=2)],
                                                       alpha=1.0, alpha1=2.0, u_min=-2.0, u_max=2.0),
        "function barrier": cbfkit.make_safety_filter(di, [FunctionBarrier(value=speed_limit, grad=speed_limit_grad)]),
    }


@pytest.fixture(scope="module")
def filters():
    return _filters()


def _objects() -> dict:
    return {
        "single_integrator(1)": cbfkit.single_integrator(1),
        "single_integrator(3)": cbfkit.single_integrator(3),
        "double_integrator": cbfkit.double_integrator(),
        "unicycle": cbfkit.unicycle(),
        "multi_agent.unicycles(3)": multi_agent.unicycles(3),
        "disk": cbfkit.disk((1.0, 0.0), 0.5),
        "disk, relative degree 2": cbfkit.disk((1.0, 0.0), 0.5, relative_degree=2),
        "ellipse": cbfkit.ellipse((0.0, 1.0), (0.5, 0.2), 0.3),
        "QuadraticBarrier": QuadraticBarrier(np.array([0.5, 0.5]), np.diag([1.0, 4.0]), 0.3),
        "FunctionBarrier": FunctionBarrier(value=speed_limit, grad=speed_limit_grad),
        "as_alpha(2.0)": as_alpha(2.0),
        "linear_alpha(0.5)": linear_alpha(0.5),
        "as_alpha(callable)": as_alpha(cubic_alpha),
        "wmr.go_to_goal_point": wmr.go_to_goal_point((1.0, 2.0), 1.0, 0.5),
    }


@pytest.mark.parametrize("name", sorted(_objects()))
def test_object_round_trips_and_evaluates_the_same(name):
    obj = _objects()[name]
    copy = pickle.loads(pickle.dumps(obj))
    assert type(copy) is type(obj)
    rng = np.random.default_rng(3)
    if isinstance(obj, cbfkit.ControlAffine):
        X = rng.uniform(-2, 2, (8, obj.n))
        u = rng.uniform(-1, 1, obj.m)
        assert (copy.name, copy.n, copy.m, copy.batched) == (obj.name, obj.n, obj.m, obj.batched)
        for x in X:
            assert copy(x, u).tobytes() == obj(x, u).tobytes()
    elif hasattr(obj, "value"):
        d = 4 if isinstance(obj, FunctionBarrier) else 2
        for y in rng.uniform(-2, 2, (8, d)):
            assert np.float64(copy.value(y)).tobytes() == np.float64(obj.value(y)).tobytes()
            assert np.asarray(copy.grad(y)).tobytes() == np.asarray(obj.grad(y)).tobytes()
        assert copy.relative_degree == obj.relative_degree
    else:                                   # a class-K function or a point law: arrays in, arrays out
        z = rng.uniform(-2, 2, (8, 2))
        for v in z:
            assert np.asarray(copy(v)).tobytes() == np.asarray(obj(v)).tobytes()


@pytest.mark.parametrize("name", ["closed form", "daqp, bounds", "class-K callable", "robust", "sampled-data",
                                  "relative degree 2", "function barrier"])
def test_filter_round_trips_to_the_same_bits(filters, name):
    filt = filters[name]
    copy = pickle.loads(pickle.dumps(filt))
    X, U = _states(filt.system.n), _u_ref(filt.system.m)
    assert evaluate(copy, X, U) == evaluate(filt, X, U)
    assert evaluate_batch(copy, X, U) == evaluate_batch(filt, X, U)
    statuses = {r[0] for r in evaluate(filt, X, U)}
    assert "optimal" in statuses          # the batch exercises the filter (not only failures)


def test_closed_loop_of_a_round_tripped_controller(filters):
    """filtered_controller is a FilteredController dataclass: the same trajectory after pickling."""
    ctrl = cbfkit.filtered_controller(filters["closed form"], forward)
    copy = pickle.loads(pickle.dumps(ctrl))
    si = cbfkit.single_integrator(2)
    a = cbfkit.simulate(si, ctrl, np.zeros(2), 3.0, 0.05)
    b = cbfkit.simulate(pickle.loads(pickle.dumps(si)), copy, np.zeros(2), 3.0, 0.05)
    assert a.x.tobytes() == b.x.tobytes() and a.u.tobytes() == b.u.tobytes() and a.status == b.status


@pytest.mark.parametrize("solver", ["planar", "osqp"])
def test_wmr_controllers_pickle_as_their_call(solver):
    """wmr.cbf_controller / nominal_controller: the copy is rebuilt from the scene (fresh warm
    starts, as a new controller): the same steps as the original from its first call on."""
    from cbfkit.papers.amertet2025.scenes import S1

    ctrl = wmr.cbf_controller(S1, solver=solver)
    copy = pickle.loads(pickle.dumps(ctrl))
    x = np.asarray(S1.start, float)
    for k in range(5):
        a, b = ctrl(0.1 * k, x), copy(0.1 * k, x)
        assert a.status == b.status and a.u.tobytes() == b.u.tobytes() and a.h.tobytes() == b.h.tobytes()
        x = x + 0.1 * np.array([np.cos(x[2]) * a.u[0], np.sin(x[2]) * a.u[0], a.u[1]])
    nom = pickle.loads(pickle.dumps(wmr.nominal_controller(S1)))
    assert nom(0.0, x).u.tobytes() == wmr.nominal_controller(S1)(0.0, x).u.tobytes()


@pytest.mark.parametrize("solver,warm", [("auto", True), ("osqp", False)])
def test_multi_robot_controller_round_trips_to_the_same_steps(solver, warm):
    """multi_agent.controller: a MultiRobotController dataclass with its CentralizedCbfQp (the
    DAQP warm start included): the copy takes the same steps as the original. (Once OSQP has
    solved, the QP holds OSQP's solver object, which does not pickle: pickle it before.)"""
    from cbfkit.papers.amertet2025.scenes import benchmark_scene

    scene = benchmark_scene(3)
    ctrl, _ = multi_agent.controller(scene, solver=solver)
    x = np.asarray(scene.starts, float).ravel()
    if warm:
        ctrl(0.0, x)
    copy = pickle.loads(pickle.dumps(ctrl))
    system = multi_agent.unicycles(scene.n)
    for k in range(4):
        a, b = ctrl(k * scene.dt, x), copy(k * scene.dt, x)
        assert a.status == b.status and a.u.tobytes() == b.u.tobytes() and a.h.tobytes() == b.h.tobytes()
        x = x + scene.dt * system(x, a.u)


# --------------------------------------------------------------------------- lambdas: pickle no, cloudpickle yes
def _lambda_filter():
    bar = FunctionBarrier(value=lambda x: 1.0 - x[2] ** 2 - x[3] ** 2,
                          grad=lambda x: np.array([0.0, 0.0, -2 * x[2], -2 * x[3]]))
    return cbfkit.make_safety_filter(cbfkit.double_integrator(), [bar])


def test_a_lambda_barrier_does_not_pickle_but_cloudpickles():
    filt = _lambda_filter()
    with pytest.raises((pickle.PicklingError, AttributeError, TypeError)):
        pickle.dumps(filt)
    cloudpickle = pytest.importorskip("cloudpickle", reason="cloudpickle (with Dask, the certify extra) not installed")
    copy = pickle.loads(cloudpickle.dumps(filt))
    X, U = _states(4), _u_ref(2)
    assert evaluate(copy, X, U) == evaluate(filt, X, U)


def test_function_barrier_docstring_says_so():
    doc = FunctionBarrier.__doc__
    assert "does not pickle" in doc and "cloudpickle" in doc


# --------------------------------------------------------------------------- workers
def test_filter_in_a_spawned_process_pool_worker(filters):
    """Shipped to a fresh interpreter (spawn): the same bits per call and batched."""
    filt = filters["daqp, bounds"]
    X, U = _states(2), _u_ref(2)
    with cf.ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn")) as pool:
        per_call = pool.submit(evaluate, filt, X, U)
        batched = pool.submit(operator.methodcaller("batch", X, U), filt)
        mapped = list(pool.map(filt, X, U, chunksize=16))
        per_call, (fb, hb) = per_call.result(timeout=60), batched.result(timeout=60)
    assert per_call == evaluate(filt, X, U)
    assert batch_bits(fb, hb) == evaluate_batch(filt, X, U)
    assert [result_bits(*r) for r in mapped] == evaluate(filt, X, U)


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed", reason="Dask distributed (the certify extra) not installed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster, distributed.Client(cluster) as client:
        yield client


def test_filter_on_a_dask_worker_process(filters, dask_client):
    """The worker is another process (its pid differs): per call, batched, and a lambda barrier
    (Dask falls back to cloudpickle), all the same bits."""
    import os

    assert dask_client.submit(os.getpid, pure=False).result(timeout=60) != os.getpid()
    filt = filters["relative degree 2"]
    X, U = _states(4), _u_ref(2)
    per_call = dask_client.submit(evaluate, filt, X, U, pure=False)
    fb, hb = dask_client.submit(operator.methodcaller("batch", X, U), filt, pure=False).result(timeout=60)
    assert per_call.result(timeout=60) == evaluate(filt, X, U)
    assert batch_bits(fb, hb) == evaluate_batch(filt, X, U)
    lam = _lambda_filter()
    X4 = _states(4, 16)
    assert dask_client.submit(evaluate, lam, X4, U[:16], pure=False).result(timeout=60) == evaluate(lam, X4, U[:16])
    ctrl = cbfkit.filtered_controller(filters["closed form"], forward)
    step = dask_client.submit(ctrl, 0.0, np.array([0.1, 0.0]), pure=False).result(timeout=60)
    ref = ctrl(0.0, np.array([0.1, 0.0]))
    assert step.u.tobytes() == ref.u.tobytes() and step.status == ref.status


def test_wmr_controller_on_a_dask_worker(dask_client):
    from cbfkit.papers.amertet2025.scenes import S1

    ctrl = wmr.cbf_controller(S1)
    x = np.asarray(S1.start, float)
    got = dask_client.submit(functools.partial(ctrl, 0.0), x, pure=False).result(timeout=60)
    ref = wmr.cbf_controller(S1)(0.0, x)
    assert got.u.tobytes() == ref.u.tobytes() and got.status == ref.status
