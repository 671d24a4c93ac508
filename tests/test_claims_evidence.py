"""Evidence for claims-ledger entries whose deciding numbers no notebook cell asserts.

Each test computes the numbers that an entry of ``cbfkit/papers/claims.yaml`` quotes and
asserts them at the precision the reason writes them; the entry links the test by node id and
``tests/test_claims.py`` checks that each deciding number occurs in the test's own source.
Everything here runs in well under a second.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cbfkit import multi_agent as ma
from cbfkit.dynamics import lookahead_inverse, lookahead_point
from cbfkit.errors import CbfkitError
from cbfkit.papers.amertet2025.scenes import FIELD8


def test_a04_bad_deployment_lists_six_violated_conditions():
    """A04: the scene of chapter 8 (robot 0 starts inside obstacle 0, robot 3's goal next to
    robot 2's) violates the corrected eqs. 4-7 in 6 places, each named."""
    bad = replace(
        FIELD8,
        starts=((-2.0, -2.3, 0.0),) + FIELD8.starts[1:],
        goals=FIELD8.goals[:3] + ((6.5, 1.5),) + FIELD8.goals[4:],
    )
    msgs = ma.deployment_violations(bad)
    assert f"{len(msgs)} violated" == "6 violated"
    kinds = sorted({m.split(":")[0] for m in msgs})
    assert kinds == ["eq. 6 target/target", "eq. 7 straight line", "start/obstacle"]
    with pytest.raises(CbfkitError, match="violates 6 deployment condition"):
        ma.check_deployment(bad)


def test_a29_worst_disturbance_penetrates_within_the_issf_bound():
    """A29: worst-case disturbance 0.2 m/s, chapter 10's scene: the nominal CBF-QP enters the
    obstacle by 0.0855 m, the bound r - s* is 0.0950 m, the robust CBF keeps 0.0090 m."""
    from cbfkit.papers.chapters import robustness as R
    from cbfkit.papers.chapters.robustness_scenario import ROBUSTNESS as S

    c, r = np.asarray(S.base.obstacle_center), S.base.obstacle_radius

    def clearance(robust):
        res = R.disturbance_run(0.2, robust, S)
        return float((np.linalg.norm(res.x - c, axis=1) - r).min())

    assert f"{clearance(False):.4f}" == "-0.0855"
    assert f"{R.issf_penetration_bound(0.2, S.alpha, r):.4f}" == "0.0950"
    assert f"{clearance(True):.4f}" == "0.0090"


def _track(printed: bool, k: float = 2.0, speed: float = 0.5, a: float = 0.2,
           dt: float = 1e-2, t_final: float = 20.0) -> float:
    """Final distance between the look-ahead point and a reference moving at ``speed`` along
    x, under eq. 16 as printed (k times (r - p + r')) or corrected (r' + k (r - p))."""
    x = np.array([0.0, 0.0, 0.0])
    rdot = np.array([speed, 0.0])
    for i in range(int(round(t_final / dt))):
        r = rdot * (i * dt)
        p = lookahead_point(x, a)
        up = k * (r - p + rdot) if printed else rdot + k * (r - p)
        v, w = lookahead_inverse(x[2], a) @ up
        x = x + dt * np.array([v * np.cos(x[2]), v * np.sin(x[2]), w])
    return float(np.linalg.norm(rdot * t_final - lookahead_point(x, a)))


def test_eq16_as_printed_tracks_a_moving_reference_only_for_k_equal_1():
    """A41: with the reference velocity inside the gain (eq. 16 as printed) the point settles
    (1 - k) r'/k from a reference moving at 0.5 m/s: 0.2500 m for k = 2; corrected, below 1e-6 m."""
    assert f"{_track(True):.4f}" == "0.2500"
    assert _track(True, k=1.0) < 1e-6
    assert _track(False) < 1e-6


def test_eq26_along_the_optimal_safe_control_l_decreases_while_v_is_constant():
    """A46: double integrator p'' = u, |u| <= 1, wall l = p >= 0, from (p, v) = (1, -1). The
    value is V = p - v^2/2 (v < 0); under full braking V stays 0.50 while l falls at -1.00 m/s,
    so eq. 26's l' = V' >= 0 fails."""
    dt, x = 1e-4, np.array([1.0, -1.0])
    V = lambda s: s[0] - max(-s[1], 0.0) ** 2 / 2
    ls, Vs = [x[0]], [V(x)]
    for _ in range(5000):  # 0.5 s of full braking, u = +1
        x = x + dt * np.array([x[1] + dt / 2, 1.0])
        ls.append(x[0])
        Vs.append(V(x))
    l_rate = (ls[1] - ls[0]) / dt
    assert f"{l_rate:.2f}" == "-1.00" and f"{Vs[0]:.2f}" == "0.50"
    assert max(abs(v - Vs[0]) for v in Vs) < 1e-9 and ls[-1] < ls[0]
