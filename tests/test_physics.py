"""cbfkit.physics: the MuJoCo differential-drive robot under chapter 7's filter (chapter 11)."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("mujoco")

from cbfkit.errors import CbfkitError                                   # noqa: E402
from cbfkit.physics import ROBOT, Terrain, build_model, wheel_speeds    # noqa: E402
from cbfkit.physics import campaign, sim                                # noqa: E402
from cbfkit.physics.model import BODY_RADIUS, TRACK, WHEEL_RADIUS       # noqa: E402


def test_import_cbfkit_does_not_load_mujoco():
    code = "import sys, cbfkit, cbfkit.physics, cbfkit.certify; print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("kw", [{"friction": 0.2}, {"friction": 1.5}, {"slope": 0.3}, {"bumps": 0.05},
                                {"payload": -1.0}, {"delay": 3}, {"delay": 1.5}, {"control_dt": 0.051},
                                {"payload_offset": (0.1, 0.0)}])
def test_terrain_rejects_out_of_range(kw):
    with pytest.raises(CbfkitError, match="Terrain"):
        Terrain(**kw)


def test_wheel_speeds_invert_the_unicycle():
    wl, wr = wheel_speeds(0.5, 1.2)
    assert math.isclose(WHEEL_RADIUS * (wl + wr) / 2, 0.5) and math.isclose(WHEEL_RADIUS * (wr - wl) / TRACK, 1.2)


@pytest.mark.parametrize("heading", [0.0, 1.0, math.pi / 2, 2.5, math.pi])
def test_contact_iff_the_body_disc_overlaps(heading):
    """Every robot geom lies inside the body disc and reaches it: MuJoCo reports a contact with
    an obstacle 3 mm inside the disc's reach, none 3 mm outside, whatever the heading."""
    import mujoco

    for gap, expect in ((-0.003, True), (0.003, False)):
        r = 0.4
        c = (BODY_RADIUS + r + gap) * np.array([math.cos(heading + 0.3), math.sin(heading + 0.3)])
        model, obs_ids, rob_ids = build_model(Terrain(), [(c[0], c[1], r)], (0.0, 0.0, heading))
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        hit = any((g.geom1 in obs_ids) != (g.geom2 in obs_ids) for g in (data.contact[i] for i in range(data.ncon)))
        assert hit == expect, (heading, gap)


def test_run_realises_the_commanded_motion_on_flat_dry_ground():
    scene, _ = campaign.draw_scene(3)
    res = sim.run(scene, Terrain(friction=1.0), filter="robust", t_final=4.0)
    g = sim.gap(res)
    assert g["v_rms"] < 0.1 and res.failures == 0 and np.all(np.isfinite(res.x))
    assert res.u.shape == (80, 2) and res.x.shape == (80 * 25 + 1, 3)


def test_delay_shifts_the_applied_command():
    scene, terrain = campaign.draw_scene(4)
    from dataclasses import replace
    res = sim.run(scene, replace(terrain, delay=2), t_final=2.0)
    assert np.array_equal(res.u_applied[2:], res.u[:-2]) and not res.u_applied[:2].any()


def test_robust_margin_is_margin_plus_bound_over_alpha():
    scene, _ = campaign.draw_scene(0)
    assert math.isclose(sim.filter_scene(scene, "robust").margin, 0.05 + sim.DISTURBANCE_BOUND / scene.alpha)
    with pytest.raises(CbfkitError, match="filter"):
        sim.filter_scene(scene, "exact")


#: the small campaign of make test (the chapter runs a larger one; certify runs 1,000)
SEEDS = range(6)


@pytest.fixture(scope="module")
def small_campaign():
    return {f: [campaign.outcome(s, f) for s in SEEDS] for f in sim.FILTERS}


def test_robust_filter_keeps_every_body_clear(small_campaign):
    rows = small_campaign["robust"]
    assert all(r["finite"] and not r["violation"] and r["failures"] == 0 for r in rows)
    assert min(r["clearance"] for r in rows) > 0.05 - 1e-9        # the proposition: clearance >= margin
    kin = small_campaign["kinematic"]
    assert min(r["clearance"] for r in rows) > min(r["clearance"] for r in kin)


def test_measured_error_within_the_bound(small_campaign):
    for f in sim.FILTERS:
        assert all(r["dev_near"] <= sim.DISTURBANCE_BOUND for r in small_campaign[f]), f


def test_certify_registers_both_filters():
    from cbfkit.certify import CONTROLLERS, PHYSICS_CONTROLLERS, run_campaign
    assert PHYSICS_CONTROLLERS == ("unicycle-physics", "unicycle-physics-kinematic")
    assert not set(PHYSICS_CONTROLLERS) & set(CONTROLLERS)     # chapter 10's campaign does not run them
    d = run_campaign("unicycle-physics", 2, 0, n_jobs=1).as_dict()
    assert d["scenarios"] == 2 and d["violations"] == 0 and d["raised"] == 0 and d["nan"] == 0
    assert d["worst_h"] > 0.05 - 1e-9
