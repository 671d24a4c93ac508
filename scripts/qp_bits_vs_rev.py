"""Bit-for-bit check of cbf_qp, SafetyFilter (per call and batched) against cbfkit/qp.py at a git
revision (default 8b68147), on random instances: every field of every result and every h compared
as bytes. Exits non-zero on the first difference.

    PYTHONPATH=. .venv/bin/python scripts/qp_bits_vs_rev.py [REV]
"""
import importlib.util, subprocess, sys, numpy as np
from cbfkit import qp
from cbfkit import filters
from cbfkit.barriers import disk, ellipse
from cbfkit.dynamics import single_integrator, unicycle, ControlAffine
REV = sys.argv[1] if len(sys.argv) > 1 else "8b68147"
src = subprocess.run(["git", "show", f"{REV}:cbfkit/qp.py"], capture_output=True, text=True, check=True).stdout
src = src.replace("from .kkt import", "from .clf_cbf import")      # kkt.py is clf_cbf.py since
spec = importlib.util.spec_from_loader("cbfkit._qp_main", loader=None)
old = importlib.util.module_from_spec(spec); old.__package__ = "cbfkit"; sys.modules[spec.name] = old
exec(compile(src, f"{REV}:cbfkit/qp.py", "exec"), old.__dict__)
def same(r, s):
    for f in ("status", "method", "retries"):
        assert getattr(r, f) == getattr(s, f), (f, r, s)
    for f in ("u", "active", "multipliers"):
        a, b = getattr(r, f), getattr(s, f)
        assert (a is None) == (b is None), (f, r, s)
        if a is not None:
            assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), (f, r, s)
F = np.zeros((4, 4)); F[0, 2] = F[1, 3] = 1.0; G = np.vstack([np.eye(2), np.eye(2)])
drift = ControlAffine("drifting", 4, 2, lambda x: F @ x, lambda x: G.copy(), linear=(F, G))
bars = [disk((0.0, 0.0), 1.0), disk((2.5, 0.5), 0.8), ellipse((-2.0, 1.0), (1.2, 0.5), 0.4), disk((-1e6, 0), 1.0)]
rng = np.random.default_rng(0)
n = 0
for system in (single_integrator(2), drift, unicycle()):
    for sel in ([0], [1], [0, 1], [1, 2], [0, 3], [2], [0, 1, 2]):
        for alpha, dbar in ((1.0, 0.0), (1.3, 0.3), (7.0, 0.0)):
            for lim in ({}, dict(u_min=-1.5, u_max=1.5)):
                B = [bars[i] for i in sel]
                nf = filters.make_safety_filter(system, B, alpha, disturbance_bound=dbar, **lim)
                of = old.make_safety_filter(system, B, alpha, disturbance_bound=dbar, **lim)
                X = np.column_stack([rng.uniform(-4, 4, (150, 2)), rng.uniform(-3, 3, (150, system.n - 2))])
                U = rng.normal(size=(150, 2)) * rng.choice([0.01, 1.0, 3.0, 1e3])
                for x, u in zip(X, U):
                    r, h = nf(x, u); s, g = of(x, u)
                    same(r, s); assert h.tobytes() == g.tobytes()
                    A, b, _ = nf.rows(x)
                    same(qp.cbf_qp(u, A, b, **lim),
                         old.cbf_qp(u, A, b, **lim))
                    n += 1
                if not lim:
                    ob, oh = of.batch(X, U); nb, nh = nf.batch(X, U)
                    for fld in ("u", "status", "active", "multipliers", "method", "retries"):
                        assert getattr(ob, fld).tobytes() == getattr(nb, fld).tobytes(), fld
                    assert oh.tobytes() == nh.tobytes()
print(f"bit-identical to {REV} on {n} filter calls, as many cbf_qp calls, and the batches")
