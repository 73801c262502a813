"""The compiled core (gid_pin.control.native) gives the numba kernel's numbers: every benchmark model, every reading."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import zlib

import numpy as np
import pytest
from conftest import ROOT
from test_fastlaw import MODELS, READINGS

import gid_pin as gp
from gid_pin.control import fastlaw, native
from gid_pin.errors import SingularGainError

pytestmark = pytest.mark.skipif(not native.available(), reason=f"compiled core not in use: {native.reason()}")

FIELDS = ("tau", "F", "u_r", "u_r_dot", "e_q", "e_u", "A", "A_s", "X", "q_r", "qd_r")


def _gap(a, b) -> float:
    """Largest difference, relative to the field's size (at least 1)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.abs(a - b).max() / max(1.0, float(np.abs(b).max())))


@pytest.mark.parametrize("name", list(MODELS))
def test_native_and_numba_agree_to_1e12(name):
    """Every field of the ControlStep, every reading and guard, states outside, inside the damped region and near 0."""
    robot = MODELS[name]
    n = robot.nv
    ref = gp.default_reference(robot)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 1)
    worst = 0.0
    for kw in READINGS:
        kw = {"guard": "none", **kw}
        params = gp.GIDParameters(Q=60 * np.eye(n) + 0.1 * np.diag(np.arange(n)), a1=6.0, a2=8.0, **kw)
        ctrl = gp.GIDController(robot, ref, params)
        assert ctrl._core is not None
        for k in range(6):
            t = float(rng.uniform(0, 10))
            scale = (1.0, 0.2, 1e-4)[k % 3]
            q = robot.configuration(ref(t).q + scale * rng.normal(size=n) / np.sqrt(n))
            u, u_r = rng.normal(size=n), rng.normal(size=n)
            a, b = native.step(ctrl, t, q, u, u_r), fastlaw.step(ctrl, t, q, u, u_r)
            assert a.damped == b.damped
            for f in FIELDS:
                gap = _gap(getattr(a, f), getattr(b, f))
                worst = max(worst, gap)
                assert gap <= 1e-12, f"{name} {kw} {f}: gap {gap:.2e}"
            for f in ("phi", "phi_dot", "B"):
                assert abs(getattr(a, f) - getattr(b, f)) <= 1e-12 * max(1.0, abs(getattr(b, f))), f"{name} {kw} {f}"
    assert worst <= 1e-12


def test_the_default_controller_runs_on_the_compiled_core(rp_robot):
    ref = gp.PaperRPReference()
    ctrl = gp.GIDController(rp_robot, ref, gp.GIDParameters(Q=np.eye(2)))
    assert ctrl._core is not None
    assert gp.GIDController(rp_robot, ref, gp.GIDParameters(Q=np.eye(2)), implementation="numba")._core is None
    assert gp.GIDController(rp_robot, ref, gp.GIDParameters(Q=np.eye(2), sylvester="kronecker"))._core is None


def test_a_singular_gain_raises_as_on_the_numba_path(rp_robot):
    """delta = 0.0 is refused by GIDParameters; h = 2 - c only singular on the damped branch's c = h |A|^2 / beta^2."""
    params = gp.GIDParameters(Q=np.eye(2), beta=0.6, delta=-0.5)  # h = 1.5: c = 1 at |A| = beta sqrt(2/3)
    ctrl = gp.GIDController(rp_robot, gp.PaperRPReference(), params)
    x = ctrl.reference(0.0).q + np.array([0.6 * np.sqrt(1 / 1.5) / 2, 0.0])  # |A| = 2 |e_q|
    q, u = rp_robot.configuration(x), np.zeros(2)
    with pytest.raises(SingularGainError) as fast:
        native.step(ctrl, 0.0, q, u, u)
    with pytest.raises(SingularGainError) as slow:
        fastlaw.step(ctrl, 0.0, q, u, u)
    assert str(fast.value) == str(slow.value)


def test_a_mass_matrix_that_is_not_positive_definite_raises_linalgerror(rp_robot):
    import pinocchio as pin

    model = rp_robot.model.copy()  # the slider's link without mass: M(q) singular (load_urdf would refuse it)
    model.inertias[2] = pin.Inertia.Zero()
    robot = gp.RobotModel(model, "massless slider")
    ctrl = gp.GIDController(robot, gp.PaperRPReference(), gp.GIDParameters(Q=np.eye(2)))
    with pytest.raises(np.linalg.LinAlgError):
        native.step(ctrl, 0.0, np.array([0.1, 1.0]), np.zeros(2), np.zeros(2))


def test_a_state_that_is_not_finite_is_refused_before_m_is_factorised(rp_robot):
    ctrl = gp.GIDController(rp_robot, gp.PaperRPReference(), gp.GIDParameters(Q=np.eye(2)))
    for args, key in (((np.array([0.1, np.nan]), np.zeros(2), np.zeros(2)), "q"),
                      ((np.zeros(2), np.array([np.inf, 0.0]), np.zeros(2)), "u"),
                      ((np.zeros(2), np.zeros(2), np.array([0.0, -np.inf])), "u_r")):  # fmt: skip
        with pytest.raises(gp.ParameterError, match=f"^{key}: expected 2 finite numbers"):
            native.step(ctrl, 0.0, *args)


def test_wrong_sizes_are_refused_not_read_out_of_bounds(rp_robot):
    ctrl = gp.GIDController(rp_robot, gp.PaperRPReference(), gp.GIDParameters(Q=np.eye(2)))
    with pytest.raises(ValueError, match="nq"):
        ctrl._core.law(np.zeros(3), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2),
                       np.empty((7, 2)), np.empty((2, 2)))  # fmt: skip
    with pytest.raises(ValueError, match="7 x nv"):
        ctrl._core.law(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2),
                       np.empty((6, 2)), np.empty((2, 2)))  # fmt: skip


def test_a_controller_pickles_and_rebuilds_its_core(rp_robot):
    ctrl = gp.GIDController(rp_robot, gp.PaperRPReference(), gp.GIDParameters(Q=np.eye(2)))
    copy = pickle.loads(pickle.dumps(ctrl))
    assert copy._core is not None and copy._core is not ctrl._core
    q, u = rp_robot.configuration([0.3, 1.2]), np.array([0.1, -0.2])
    assert np.array_equal(copy(0.5, q, u, u).F, ctrl(0.5, q, u, u).F)


def test_gid_pin_native_0_falls_back_to_numba():
    """With GID_PIN_NATIVE=0 the controller runs the numba kernel, and says why."""
    code = ("import numpy as np, gid_pin as gp; from gid_pin.control import native; r = gp.load_urdf('urdf/rp.urdf');"
            "c = gp.GIDController(r, gp.PaperRPReference(), gp.GIDParameters(Q=np.eye(2)));"
            "print(native.available(), c._core is None, native.reason())")  # fmt: skip
    env = dict(os.environ, GID_PIN_NATIVE="0")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split(None, 2) == ["False", "True", "disabled by GID_PIN_NATIVE=0\n"]
