"""Reliability audit 3 (../shared/reviews/reliability-audit.md), findings 1 and 5-11: each test
reproduces a finding and fails on 9b3cf7a (the audited commit); the docstrings say how."""
from __future__ import annotations

import json
import multiprocessing as mp
import os
import pickle
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

from cbfkit import (CbfkitError, FunctionBarrier, Trajectory, disk, double_integrator, filtered_controller,
                    make_safety_filter, simulate, single_integrator, unicycle)
from cbfkit import cli

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = {**os.environ, "PYTHONPATH": ROOT + os.pathsep + os.environ.get("PYTHONPATH", "")}
PY = sys.executable


def _run(args, timeout=120, **kw):
    return subprocess.run([PY, "-m", "cbfkit", *args], cwd=ROOT, env=ENV, capture_output=True, text=True,
                          timeout=timeout, **kw)


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "error" in lines[0] and "Traceback" not in err, err
    return lines[0]


# ----------------------------------------------------------------------------- finding 1
def _job_leaving_a_worker(seconds: float):
    """A job that leaves a non-daemon child process behind, as joblib's reusable loky executor
    leaves its idle workers (alive for 300 s)."""
    p = mp.get_context("fork").Process(target=time.sleep, args=(seconds,), daemon=False)
    p.start()
    return p.pid


def test_run_isolated_returns_without_joining_leftover_workers():
    """Finding 1: the forked child joined its non-daemon children at exit (multiprocessing's exit
    handler), so ``certify`` with joblib workers hung after its work. On 9b3cf7a this call takes
    the sleeper's 20 s; now the child leaves with os._exit once the result is sent."""
    t0 = time.monotonic()
    pid = cli.run_isolated(_job_leaving_a_worker, 20.0)
    took = time.monotonic() - t0
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    assert took < 10.0, f"run_isolated waited {took:.1f} s for a worker the job left behind"


def test_certify_cli_with_joblib_workers_returns():
    """Finding 1 end to end: ``certify`` with 2 joblib workers, 3 runs, each returns (rc 0, one
    JSON object, nothing on stderr: no loky 'leaked folder' warning). On 9b3cf7a about half of
    such runs never returned (here: killed after 60 s)."""
    for seed in (1, 2, 3):
        p = _run(["certify", "single-integrator", "--scenarios", "4", "--seed", str(seed), "--jobs", "2", "--json"],
                 timeout=60)
        assert p.returncode == 0, p.stderr
        assert json.loads(p.stdout)["scenarios"] == 4
        assert p.stderr == "", p.stderr


def test_sigterm_to_the_parent_stops_the_computation(tmp_path):
    """``kill PID`` on the command (audit 3's CLI battery, not covered there): on 9b3cf7a the
    parent died at once and its forked child computed on, orphaned (and a created output folder
    was left); now the parent stops the child, removes what it created, exit 143, one line."""
    out = tmp_path / "runs" / "sub"
    for args in (["certify", "single-integrator", "--scenarios", "400", "--seed", "0", "--jobs", "1", "--json"],
                 ["reproduce", "basics", "--save-trajectories", str(out)]):
        p = subprocess.Popen([PY, "-m", "cbfkit", *args], cwd=ROOT, env=ENV, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        try:
            children = []
            for _ in range(300):                      # until the computing child exists
                time.sleep(0.02)
                try:
                    with open(f"/proc/{p.pid}/task/{p.pid}/children") as f:
                        children = [int(c) for c in f.read().split()]
                except OSError:
                    break
                if children:
                    break
            assert children, "no computing child appeared"
            time.sleep(0.3)
            p.send_signal(signal.SIGTERM)
            so, se = p.communicate(timeout=30)
        finally:
            if p.poll() is None:
                p.kill()
                p.communicate()
        if p.returncode == 0:                         # finished before the signal: nothing to test
            continue
        assert p.returncode == 143, se
        assert _one_line_msg(se) == "cbfkit: terminated"
        time.sleep(0.2)
        for c in children:
            assert not os.path.exists(f"/proc/{c}") or open(f"/proc/{c}/stat").read().split()[2] == "Z", c
        assert not out.exists() and not out.parent.exists()


def _tagged_processes(tag: str) -> list[int]:
    """Live (not zombie) processes whose environment carries ``CBFKIT_TEST_TAG=tag``."""
    pids = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/environ", "rb") as f:
                if f"CBFKIT_TEST_TAG={tag}".encode() not in f.read().split(b"\0"):
                    continue
            with open(f"/proc/{d}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] != "Z":
                    pids.append(int(d))
        except OSError:
            continue
    return pids


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_campaign_leaves_no_worker_processes(sig):
    """Ctrl-C (SIGINT to the whole process group, as a terminal or ``timeout -s INT`` sends it) or
    ``kill`` during a campaign on 2 joblib workers: one line, exit 130 / 143, and no process
    left. Before, the loky workers and resource tracker stayed, idle and owned by init, for
    minutes (audit 3 re-run), and loky printed 'leaked semlock objects' warnings."""
    tag = f"{os.getpid()}-{sig}-{time.time_ns()}"
    p = subprocess.Popen([PY, "-m", "cbfkit", "certify", "single-integrator", "--scenarios", "100000", "--seed", "0",
                          "--jobs", "2", "--json"], cwd=ROOT, env={**ENV, "CBFKIT_TEST_TAG": tag},
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                         # a shell's foreground command has the default SIGINT disposition (an
                         # ignored one stays ignored across exec: Python then raises no
                         # KeyboardInterrupt), as in test_cli's Ctrl-C test
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        for _ in range(600):                       # until the workers run (the child plus 2)
            time.sleep(0.05)
            if len(_tagged_processes(tag)) >= 4 or p.poll() is not None:
                break
        if p.poll() is not None:                   # ended before the signal: say how
            for pid in _tagged_processes(tag):
                os.kill(pid, signal.SIGKILL)
            so, se = p.communicate(timeout=30)
            pytest.fail(f"the command ended before the signal: rc {p.returncode}, stderr {se!r}")
        assert len(_tagged_processes(tag)) >= 4, "the workers did not start"
        time.sleep(0.5)
        if sig == signal.SIGINT:
            os.killpg(p.pid, sig)
        else:
            p.send_signal(sig)
        so, se = p.communicate(timeout=60)
    finally:
        if p.poll() is None or _tagged_processes(tag):     # nothing may outlive the test
            for pid in _tagged_processes(tag):
                os.kill(pid, signal.SIGKILL)
            p.communicate(timeout=30)
    assert p.returncode == (130 if sig == signal.SIGINT else 143), se
    assert _one_line_msg(se) == ("cbfkit: interrupted" if sig == signal.SIGINT else "cbfkit: terminated")
    for _ in range(50):
        if not _tagged_processes(tag):
            break
        time.sleep(0.1)
    assert _tagged_processes(tag) == []


def test_main_in_process_leaves_the_sigint_disposition_as_it_found_it():
    """cli.main run in-process (tests, a notebook) on a job that fails: before, run_isolated's
    cleanup set SIGINT to 'ignore' for good, so every process started afterwards from that
    process ignored Ctrl-C (it made the interrupted-campaign test hang in a make test run)."""
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(cli._Failure, match="the computation died"):
        cli.run_isolated(os._exit, 3)                  # the child dies: the cleanup path
    assert signal.getsignal(signal.SIGINT) is before


def _one_line_msg(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


# ----------------------------------------------------------------------------- finding 5
def test_closed_stdout_is_one_line_and_exit_1():
    """Finding 5: with stdout closed (``>&-``) 9b3cf7a gave a traceback (``'NoneType' object has
    no attribute 'write'``)."""
    p = subprocess.run([PY, "-m", "cbfkit", "certify", "single-integrator", "--scenarios", "2", "--seed", "0",
                        "--jobs", "1", "--json"], cwd=ROOT, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                       text=True, timeout=120, preexec_fn=lambda: os.close(1))
    assert p.returncode == 1
    assert "stdout is closed" in _one_line(p.stderr)


def test_claims_to_a_full_disk_is_one_line_and_exit_1():
    """Finding 5: ``claims > /dev/full`` gave a traceback on 9b3cf7a (``claims`` printed directly)."""
    with open("/dev/full", "w") as full:
        p = subprocess.run([PY, "-m", "cbfkit", "claims", "--paper", "A"], cwd=ROOT, env=ENV, stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=120)
    assert p.returncode == 1
    assert "No space left" in _one_line(p.stderr)


def test_file_size_limit_leaves_no_truncated_output(tmp_path):
    """Finding 5: under ``ulimit -f 1`` 9b3cf7a left a 1024-byte truncated file (and a traceback for
    ``claims``); now exit 1, one line, and the file as it was (empty; an appended file keeps its
    old contents)."""
    import resource

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (1024, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))

    out = tmp_path / "claims.txt"
    for mode, before in (("w", ""), ("a", "kept\n")):
        out.write_text(before)
        with open(out, mode) as f:
            p = subprocess.run([PY, "-m", "cbfkit", "claims", "--paper", "A"], cwd=ROOT, env=ENV, stdout=f,
                               stderr=subprocess.PIPE, text=True, timeout=120, preexec_fn=limit)
        assert p.returncode == 1, p.stderr
        assert "File too large" in _one_line(p.stderr)
        assert out.read_text() == before


def test_claims_output_unchanged_through_emit(capsys):
    """``claims`` now writes through the CLI's one output path; its text is unchanged."""
    from argparse import Namespace

    from cbfkit.papers import claims

    assert cli.main(["claims", "--paper", "B", "--json"]) == 0
    via_cli = capsys.readouterr().out
    claims.run(Namespace(markdown=False, paper="B", verdict=None, json=True))
    assert via_cli == capsys.readouterr().out and via_cli.count("\n") >= 1


@pytest.mark.parametrize("args,match", [
    (["--scenarios", "1000000000000"], r"--scenarios: must be an integer in \[1, 1000000\]"),
    (["--scenarios", "2", "--scheduler", "tls://127.0.0.1:1"], r"tls:// schedulers need a security"),
    (["--scenarios", "2", "--scheduler", "tcp://:::"], r"tcp://HOST:PORT"),
    (["--scenarios", "2", "--scheduler", "tcp://host:99999"], r"tcp://HOST:PORT"),
])
def test_certify_arguments_refused_in_one_line(args, match, capsys):
    """Finding 5: ``--scenarios 10**12`` gave ``cbfkit: error: MemoryError:`` and ``tls://`` a
    TypeError from inside distributed, both after forking, on 9b3cf7a; now argparse refuses them
    (exit 2, one line, before anything runs)."""
    import re

    with pytest.raises(SystemExit) as e:
        cli.main(["certify", "single-integrator", "--seed", "0", *args])
    assert e.value.code == 2
    line = _one_line(capsys.readouterr().err)
    assert re.search(match, line), line


def test_unreachable_scheduler_is_a_user_error(monkeypatch, capsys):
    """Finding 5: an unreachable scheduler was exit 1 after 30 s on 9b3cf7a, where the README
    documents 2 for user errors; now exit 2, one line naming the address."""
    pytest.importorskip("distributed")
    monkeypatch.setattr(cli, "SCHEDULER_TIMEOUT", 1)
    rc = cli.main(["certify", "single-integrator", "--scenarios", "2", "--seed", "0", "--scheduler",
                   "tcp://127.0.0.1:1"])
    assert rc == 2
    assert "--scheduler tcp://127.0.0.1:1: cannot connect" in _one_line(capsys.readouterr().err)


# ----------------------------------------------------------------------------- finding 6
_T2, _X2, _U1 = np.array([0.0, 0.1]), np.zeros((2, 2)), np.zeros((1, 2))


@pytest.mark.parametrize("kw,match", [
    ({"x": np.zeros((5, 2))}, r"x must have shape \(2, any\)"),
    ({"t": np.zeros(3)}, r"t must have shape \(2,\)"),
    ({"u_ref": np.zeros((2, 2))}, r"u_ref must have shape \(1, 2\)"),
    ({"h": np.zeros((3, 1))}, r"h must have shape \(2, any\)"),
    ({"h": np.full((2, 1), np.nan)}, r"h must be finite"),
    ({"x": np.array([[0.0, 0.0], [np.inf, 0.0]])}, r"x must be finite"),
    ({"t": np.zeros(2, complex)}, r"t must be real"),
    ({"u": np.zeros((1, 2), complex), "u_ref": np.zeros((1, 2))}, r"u must be real"),
    ({"t": np.array([0.1, 0.0])}, r"t \(sample times\) must be increasing"),
    ({"step_status": ("optimal",) * 5}, r"step_status must have 1 entries"),
    ({"step_status": ("optimal", "solver_error")}, r"step_status must have 1 entries"),
])
def test_trajectory_checks_its_arrays(kw, match):
    """Finding 6: 9b3cf7a accepted x with 5 rows for 2 times, 5 statuses for one input, NaN h and a
    complex t (``min_h`` then NaN, ``steps`` 5)."""
    args = dict(t=_T2, x=_X2, u=_U1, u_ref=_U1, h=np.zeros((2, 1)), status="completed", step_status=("optimal",))
    args.update(kw)
    with pytest.raises(CbfkitError, match=match):
        Trajectory(**args)


def test_trajectory_of_a_failed_run():
    """A failed solve that ended the run adds one status, and its sample's h may be NaN (a barrier
    that cannot be evaluated there); min_h skips it."""
    h = np.array([[1.0], [np.nan]])
    run = Trajectory(_T2, _X2, _U1, _U1, h, "solver_error", ("optimal", "solver_error"))
    assert run.steps == 2 and run.min_h == 1.0
    with pytest.raises(CbfkitError, match="h must be finite"):
        Trajectory(_T2, _X2, _U1, _U1, h[::-1], "solver_error", ("optimal", "solver_error"))


# ----------------------------------------------------------------------------- finding 7
_F = make_safety_filter(single_integrator(2), [disk((1.0, 0.0), 0.5)], 1.0)


@pytest.mark.parametrize("call,match", [
    (lambda: _F(np.array([0 + 1j, 0]), np.array([1.0, 0.0])), r"^x must be real"),
    (lambda: _F(np.zeros(2), np.array([1 + 5j, 0])), r"^u_ref must be real"),
    (lambda: _F(np.zeros(2, complex), np.array([1.0, 0.0])), r"^x must be real"),
    (lambda: _F([0j, 0j], [1.0, 0.0]), r"^x must be real"),
    (lambda: _F.batch(np.zeros((3, 2), complex), np.ones((3, 2))), r"^X must be real"),
    (lambda: simulate(single_integrator(2), filtered_controller(_F, lambda t, x: np.array([1.0, 0.0])),
                      np.array([0j, 0]), 1.0, 0.1), r"^x0 must be real"),
    (lambda: simulate(single_integrator(2), filtered_controller(_F, lambda t, x: np.array([1 + 1j, 0])),
                      np.zeros(2), 1.0, 0.1), r"nominal law returned a complex input"),
    (lambda: make_safety_filter(single_integrator(2), [FunctionBarrier(lambda p: p @ p - 1, lambda p: 2 * p + 0j)]),
     r"barriers\[0\]\.grad must return real values"),
    (lambda: make_safety_filter(single_integrator(2), [FunctionBarrier(lambda p: p @ p - 1 + 0j, lambda p: 2 * p)]),
     r"barriers\[0\]\.value must return real values"),
])
def test_complex_inputs_are_refused(call, match):
    """Finding 7: 9b3cf7a dropped the imaginary parts (a ComplexWarning at most) and returned
    'optimal' results, completed runs and filters built on the real part."""
    with pytest.raises(CbfkitError, match=match):
        call()


# ----------------------------------------------------------------------------- finding 8
def test_barrier_gradient_checked_by_central_differences():
    """Finding 8: a gradient of the wrong sign built on 9b3cf7a, and the filter passed u_ref = (-1,
    0) at (0.6, 0) unfiltered into the disk; now the build names barriers[0].grad and the numbers.
    A correct gradient, and one on a large scale, still build."""
    si = single_integrator(2)
    flip = FunctionBarrier(lambda p: float(p @ p - 0.25), lambda p: -2 * p)
    with pytest.raises(CbfkitError, match=r"barriers\[0\]\.grad does not match barriers\[0\]\.value .* grad "
                                          r"gives -1, the central difference of value 1"):
        make_safety_filter(si, [flip])
    half = FunctionBarrier(lambda p: float(p @ p - 0.25), lambda p: p)
    with pytest.raises(CbfkitError, match=r"barriers\[0\]\.grad does not match"):
        make_safety_filter(si, [half])
    make_safety_filter(si, [FunctionBarrier(lambda p: float(p @ p - 0.25), lambda p: 2 * p)])
    big = FunctionBarrier(lambda p: float(1e12 * (p @ p) - 1e6), lambda p: 2e12 * p)
    make_safety_filter(si, [big])
    tiny = FunctionBarrier(lambda p: float(1e-12 * (p @ p - 0.25)), lambda p: 2e-12 * p)
    make_safety_filter(si, [tiny])
    make_safety_filter(si, [disk((1.0, 0.0), 0.5), disk((1e8, 0.0), 1e7)])
    n = 50                                                   # a barrier on a state of 50 entries
    make_safety_filter(single_integrator(n), [FunctionBarrier(lambda x: float(x @ x - 1.0), lambda x: 2 * x,
                                                              output="state")])


@pytest.mark.parametrize("alpha,match", [
    (lambda h: -h, r"alpha must be an extended class-K function"),
    (lambda h: 2 * h + 0.1, r"alpha must be an extended class-K function"),
    (lambda h: h ** 2, r"alpha must be an extended class-K function"),
    (lambda h: "x", r"alpha \(class-K function\) must map an array"),
    (lambda h: h[:1], r"alpha \(class-K function\) must return a real array of the shape of h"),
])
def test_alpha_checked_to_be_class_k(alpha, match):
    """Finding 8: ``alpha = lambda h: -h`` (not class K) built on 9b3cf7a."""
    with pytest.raises(CbfkitError, match=match):
        make_safety_filter(single_integrator(2), [disk((1.0, 0.0), 0.5)], alpha)


def test_class_k_functions_still_build():
    for alpha in (lambda h: h ** 3, np.tanh, lambda h: 2.0 * h, np.arctan):
        make_safety_filter(single_integrator(2), [disk((1.0, 0.0), 0.5)], alpha)


# ----------------------------------------------------------------------------- finding 9
def test_simulate_stops_on_a_nan_barrier():
    """Finding 9: a barrier NaN at one state made simulate(on_failure='stop') raise 'h (barrier
    values) ... must be finite' on 9b3cf7a although the filter had reported solver_error; now the
    run stops there, status solver_error, the NaN kept in h's last row."""
    calls = {"n": 0}

    def value(p):
        calls["n"] += 1
        d = p - np.array([1.0, 0.0])
        return float("nan") if p[0] > -0.8 else float(d @ d - 0.25)

    bar = FunctionBarrier(value, lambda p: 2 * (p - np.array([1.0, 0.0])))
    filt = make_safety_filter(single_integrator(2), [bar], 1.0)
    ctrl = filtered_controller(filt, lambda t, x: np.array([1.0, 0.0]))
    run = simulate(single_integrator(2), ctrl, np.array([-1.0, 0.1]), 1.0, 0.05, on_failure="stop")
    assert run.status == "solver_error" and run.step_status[-1] == "solver_error"
    assert run.steps == len(run.u) + 1 and np.isnan(run.h[-1, 0]) and np.isfinite(run.min_h)
    assert "the run stops there" in run.message
    from cbfkit.errors import SolverError
    with pytest.raises(SolverError, match="status 'solver_error'"):
        simulate(single_integrator(2), ctrl, np.array([-1.0, 0.1]), 1.0, 0.05)


# ----------------------------------------------------------------------------- finding 10
def test_filters_and_systems_pickle_bit_for_bit():
    """Finding 10: ``pickle.dumps(make_safety_filter(single_integrator(2), [disk((1, 0), .5)]))``
    raised "Can't pickle local object 'single_integrator.<locals>.f'" on 9b3cf7a."""
    rng = np.random.default_rng(0)
    si = single_integrator(2)
    filters = [make_safety_filter(si, [disk((1, 0), 0.5)]),
               make_safety_filter(si, [disk((1, 0), 0.5), disk((0, 1.5), 0.4)]),
               make_safety_filter(si, [disk((1, 0), 0.5), disk((0, 1.5), 0.4), disk((-1, 0), 0.3)], u_min=-1.0,
                                  u_max=1.0),
               make_safety_filter(double_integrator(), [disk((1.0, 0.0), 0.5, relative_degree=2)], 2.0, alpha1=2.0),
               make_safety_filter(unicycle(), [disk((1.0, 0.0), 0.5)], 1.0,
                                  position=lambda x: x[:2] + 0.2 * np.array([np.cos(x[2]), np.sin(x[2])]),
                                  position_jacobian=lambda x: np.array([[1, 0, -0.2 * np.sin(x[2])],
                                                                        [0, 1, 0.2 * np.cos(x[2])]]))]
    for filt in filters[:4]:
        copy = pickle.loads(pickle.dumps(filt))
        n, m = filt.system.n, filt.system.m
        for _ in range(20):
            x, u = rng.uniform(-3, 3, n), rng.normal(size=m) * 2
            (a, ha), (b, hb) = filt(x, u), copy(x, u)
            assert a == b and ha.tobytes() == hb.tobytes()
            if a.u is not None:
                assert a.u.tobytes() == b.u.tobytes()
    for system in (single_integrator(3), double_integrator(), unicycle()):
        copy = pickle.loads(pickle.dumps(system))
        x = rng.normal(size=system.n)
        assert copy.f(x).tobytes() == system.f(x).tobytes() and copy.g(x).tobytes() == system.g(x).tobytes()
    si3 = single_integrator(3)
    X = rng.normal(size=(4, 3))
    assert si3.g(X).shape == (4, 3, 3) and not si3.g(X).flags.writeable and si3.g(X[0]).flags.writeable


def test_filter_in_a_spawn_pool():
    """Finding 10: a filter shipped to spawn workers gives the results it gives here."""
    filt = make_safety_filter(single_integrator(2), [disk((1, 0), 0.5), disk((0, 1.5), 0.4)])
    rng = np.random.default_rng(1)
    args = [(rng.uniform(-3, 3, 2), rng.normal(size=2)) for _ in range(6)]
    with mp.get_context("spawn").Pool(2) as pool:
        got = pool.starmap(filt, args)
    for (r, h), (x, u) in zip(got, args):
        r0, h0 = filt(x, u)
        assert r == r0 and h.tobytes() == h0.tobytes()


def test_filter_result_equality():
    """Finding 10: ``r1 == r2`` raised 'The truth value of an array ... is ambiguous' on 9b3cf7a.
    Now field-wise, arrays by value (NaN equal to NaN); a FilterBatch likewise."""
    filt = make_safety_filter(single_integrator(2), [disk((1, 0), 0.5), disk((0, 1.5), 0.4)])
    x, u = np.array([0.2, 0.3]), np.array([1.0, 1.0])
    r1, r2 = filt(x, u)[0], filt(x, u)[0]
    assert r1 == r2 and not (r1 != r2)
    assert r1 != filt(x, np.array([1.0, 0.9]))[0]
    assert r1 != "optimal" and r1 == pickle.loads(pickle.dumps(r1))
    B = filt.batch(np.array([[0.2, 0.3], [1e160, 0.0]]), np.ones((2, 2)))[0]
    assert B == pickle.loads(pickle.dumps(B)) and B != filt.batch(np.zeros((2, 2)), np.ones((2, 2)))[0]


# ----------------------------------------------------------------------------- finding 11
@pytest.mark.parametrize("umask,mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_csv_files_get_the_umask_mode(tmp_path, umask, mode):
    """Finding 11: ``write_text_atomic`` (mkstemp) created every CSV 0600 on 9b3cf7a."""
    from cbfkit.papers.output import write_text_atomic

    old = os.umask(umask)
    try:
        write_text_atomic(str(tmp_path / "a.csv"), "t,x\n0,1\n")
        write_text_atomic(str(tmp_path / "a.csv"), "t,x\n0,2\n", force=True)
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "a.csv").st_mode) == mode
    assert (tmp_path / "a.csv").read_text() == "t,x\n0,2\n"
