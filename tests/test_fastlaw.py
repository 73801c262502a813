"""The fast path (gid_pin.control.fastlaw) gives the reference path's control output on every benchmark model."""

from __future__ import annotations

import sys
import zlib

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.control import fastlaw

sys.path.insert(0, str(ROOT / "benchmarks"))
from models import benchmark_models  # noqa: E402

MODELS = benchmark_models()
MODELS["double_pendulum_continuous"] = gp.load_urdf(gp.find_robot("double_pendulum_continuous").urdf)
READINGS = [
    {},
    {"beta": 0.0},
    {"reference_velocity": "desired"},
    {"scaling": "none", "nullspace_gain": "literal"},
    {"reference_inverse": "dsgi", "scaling": "squared", "p": 3.0},
    {"guard": "floor", "rho_0": 1e-3},
    {"guard": "error_damping", "kappa": 1e-2},
    {"guard": "feedforward"},
    {"guard": "handoff", "epsilon": 5e-5},  # the scale-1e-4 states sit in the blend (5e-5 .. 1e-4 .. 2e-4)
    {"guard": "feedforward", "reference_inverse": "dsgi", "scaling": "none"},
]
FIELDS = ("F", "tau", "u_r_dot", "X", "A_s", "e_q", "e_u")


def _relative_gap(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


@pytest.mark.parametrize("name", list(MODELS))
def test_fast_and_reference_paths_agree(name):
    """Same control output to 1e-10 relative, or 10 cond(M) eps where M is ill-conditioned.

    Both paths solve with M, each to about cond(M) * eps of its own: on the arms (cond(M) up
    to about 3e3) they agree to 1e-13; on the synthetic 20- to 50-link chains (cond(M) up to
    8.5e6) the largest gap measured over 300 states was 0.5 cond(M) eps.  B is compared to
    the size of its terms, not to itself: it is a sum that cancels as e_q -> 0.
    """
    robot = MODELS[name]
    n = robot.nv
    ref = gp.default_reference(robot)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    for kw in READINGS:
        kw = {"guard": "none", **kw}  # the readings of the law as printed, then the guards
        params = gp.GIDParameters(Q=60 * np.eye(n) + 0.1 * np.diag(np.arange(n)), a1=6.0, a2=8.0, **kw)
        fast = gp.GIDController(robot, ref, params)
        slow = gp.GIDController(robot, ref, params, implementation="reference")
        assert fast._fast and not slow._fast
        for k in range(6):
            t = float(rng.uniform(0, 10))
            scale = (1.0, 0.2, 1e-4)[k % 3]  # outside, inside the damped region (109), near e_q = 0
            q = robot.configuration(ref(t).q + scale * rng.normal(size=n) / np.sqrt(n))
            u, u_r = rng.normal(size=n), rng.normal(size=n)
            a, b = fast(t, q, u, u_r), slow(t, q, u, u_r)
            tol = max(1e-10, 10 * np.linalg.cond(robot.mass_matrix(q)) * np.finfo(float).eps)
            assert a.damped == b.damped
            assert a.phi == pytest.approx(b.phi, rel=1e-12)
            e_qd, drift = u - b.qd_r, -robot.forward_dynamics(q, u, np.zeros(n))  # M^-1 (C + G)
            e, ed = np.linalg.norm(b.e_q), np.linalg.norm(e_qd)
            # the sizes of the terms of (13), a1 = 6, a2 = 8
            terms = 2 * ed**2 + 2 * e * np.linalg.norm(drift + ref(t).qdd) + 12 * e * ed + 8 * e**2
            if kw.get("guard") in ("feedforward", "handoff"):
                terms += np.linalg.norm(drift + ref(t).qdd)  # tau carries w itself
            assert abs(a.B - b.B) <= tol * terms
            for f in FIELDS:
                gap = _relative_gap(getattr(a, f), getattr(b, f))
                assert gap < tol, f"{name} {kw} {f}: relative gap {gap:.2e} (tolerance {tol:g})"


def test_kronecker_reading_takes_the_reference_path(rp_robot):
    c = gp.GIDController(rp_robot, gp.PaperRPReference(1.0), gp.GIDParameters(Q=60 * np.eye(2), sylvester="kronecker"))
    assert not c._fast


def test_unknown_implementation_is_refused(rp_robot):
    with pytest.raises(gp.GIDError, match="implementation"):
        gp.GIDController(rp_robot, gp.PaperRPReference(1.0), gp.GIDParameters(Q=60 * np.eye(2)), implementation="c++")


def test_tick_checks_and_advances_u_r_like_the_python_it_replaces():
    F, urd, e = np.array([1.0, -2.0]), np.array([0.5, 0.25]), np.array([0.3, 0.4])
    bound, ur, nxt = np.array([10.0, 10.0]), np.array([1.0, 2.0]), np.empty(2)
    assert fastlaw.tick(F, urd, e, bound, 1.0, ur, 1e-3, nxt) == 0
    np.testing.assert_array_equal(nxt, ur + 1e-3 * urd)
    assert fastlaw.tick(np.array([np.nan, 0.0]), urd, e, bound, 1.0, ur, 1e-3, nxt) == 1
    assert fastlaw.tick(F, np.array([0.0, np.inf]), e, bound, 1.0, ur, 1e-3, nxt) == 1
    assert fastlaw.tick(np.array([11.0, 0.0]), urd, e, bound, 1.0, ur, 1e-3, nxt) == 2
    assert fastlaw.tick(F, urd, e, bound, 0.49, ur, 1e-3, nxt) == 3  # |e_q| = 0.5
    assert fastlaw.tick(F, urd, e, np.full(2, np.inf), np.inf, ur, 1e-3, nxt) == 0
