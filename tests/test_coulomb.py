"""The Coulomb friction learnt at the reversals of the reference velocity (gid_pin/control/compensation/coulomb.py):
the fit of the residual's jump, the friction learnt on a plant that has it, nothing learnt where there is none, and
the compiled core's numbers."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT, compiled_against_python

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.control.compensation import Compensated, ReversalCoulomb
from gid_pin.control.compensation.coulomb import reversal_jump
from gid_pin.errors import ConfigError

UR5 = gp.find_robot("ur5").urdf
UR5_CONFIG = ROOT / "configs" / "ur5.yaml"
DT, W = 1e-3, 70


def _windows(signal, gap=0.2):
    """3 W samples before a gap of ``gap`` seconds centred at 0, and 3 W after it, of signal(tau)."""
    t_before = -0.5 * gap - 3 * W * DT + DT
    t_after = 0.5 * gap
    before = signal(t_before + DT * np.arange(3 * W))
    after = signal(t_after + DT * np.arange(3 * W))
    return before, after, t_before, t_after


def test_the_reversal_fit_finds_a_step_beside_a_quadratic():
    """r = a + b tau + d tau^2 + h H(tau): h is recovered exactly, whatever the smooth part; a smooth part alone
    gives no step (below the significance, or zero)."""
    for a, b, d, h in ((0.3, -2.0, 5.0, 1.7), (-10.0, 40.0, -80.0, -0.05), (1.0, 0.0, 0.0, 3.0)):
        before, after, tb, ta = _windows(lambda s, a=a, b=b, d=d, h=h: a + b * s + d * s * s + h * (s > 0))
        assert reversal_jump(before, after, tb, ta, DT, 3.0) == pytest.approx(h, rel=1e-9, abs=1e-9)
    before, after, tb, ta = _windows(lambda s: 0.3 - 2.0 * s + 5.0 * s * s)
    jump = reversal_jump(before, after, tb, ta, DT, 3.0)
    assert jump is None or abs(jump) < 1e-9


def test_noise_alone_is_not_learnt_and_a_step_in_noise_is():
    """White noise of 0.1 on a smooth part, 200 draws: a step of 0 passes the 3-sigma test at most 3 times (0.27 %
    expected); a step of 0.5 (14 of this geometry's standard errors, 0.036) passes every time, its estimates
    centred on 0.5 with the spread that the standard error says."""
    rng = np.random.default_rng(0)
    learnt, found = 0, []
    for _ in range(200):
        before, after, tb, ta = _windows(lambda s: 1.0 + 0.5 * s + 0.1 * rng.standard_normal(s.size))
        learnt += reversal_jump(before, after, tb, ta, DT, 3.0) is not None
        before, after, tb, ta = _windows(lambda s: 1.0 + 0.5 * s + 0.5 * (s > 0) + 0.1 * rng.standard_normal(s.size))
        found.append(reversal_jump(before, after, tb, ta, DT, 3.0))
    assert learnt <= 3, learnt
    assert all(j is not None for j in found)
    found = np.array(found)
    assert abs(found.mean() - 0.5) < 3 * 0.036 / np.sqrt(found.size), found.mean()
    assert 0.8 * 0.036 < found.std() < 1.2 * 0.036, found.std()


def test_a_step_that_is_not_at_the_reversal_is_not_learnt():
    """A push of 8.8 N m that starts inside the windows after the gap (the Panda's 20 N push in the robustness
    matrix): the step the fit finds misses the windows' means by more than FIT of it, so nothing is learnt; the same
    step at the gap is learnt exactly."""
    t_push = 0.1 + 0.11  # 0.11 s into the 0.21 s of windows after the gap
    before, after, tb, ta = _windows(lambda s: 1.0 + 0.5 * s - 8.8 * (s > t_push))
    assert reversal_jump(before, after, tb, ta, DT, 3.0) is None
    before, after, tb, ta = _windows(lambda s: 1.0 + 0.5 * s - 8.8 * (s > 0))
    assert reversal_jump(before, after, tb, ta, DT, 3.0) == pytest.approx(-8.8, rel=1e-9)


def test_a_step_anywhere_after_the_gaps_first_4_ms_is_not_learnt():
    """FIT (2 %) sits below the smallest misfit that a step off the reversal leaves in this geometry: a step of 8.8 N m
    from the sixth tick after the gap to the windows' end misses the means by at least 2.5 % of it (measured), so
    none is learnt (a step within the first 5 ticks, next to the reversal, may be, as the step at the reversal is)."""
    rejected = []
    for k in range(5, 3 * W):  # k ticks after the gap unchanged, the step at the next
        t_push = 0.1 + (k - 0.5) * DT
        before, after, tb, ta = _windows(lambda s, t_push=t_push: 1.0 + 0.5 * s - 8.8 * (s > t_push))
        rejected.append(reversal_jump(before, after, tb, ta, DT, 3.0) is None)
    assert all(rejected), [5 + i for i, r in enumerate(rejected) if not r]


def test_the_realistic_cases_friction_is_learnt_on_mujoco():
    """The robustness matrix's ``realistic`` case on the UR5 (MuJoCo's dry friction 1.3 % of the effort limits, its
    armature, masses x1.2, noise, one tick of delay), 30 s: wrist 3's friction (0.364 N m) is learnt within 10 % and
    the last 10 s stay within 3e-3 rad. The joint's catch-up after sticking leaves a misfit of 1.1 to 1.2 % of the
    jump, which the FIT of 1 % before rejected at every reversal (c_hat stayed 0 and the run ended 9.4e-3 rad off;
    measured now 1.05e-3, computed torque 8.25e-4)."""
    pytest.importorskip("mujoco")
    from gid_pin.studies.robustness import cases

    effort = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
    realistic = next(c for c in cases("wrist_3_link", 5.0, effort) if c.name == "realistic")
    cfg = load_config(UR5_CONFIG, ["simulation.mode=sampled", "plant.engine=mujoco", "simulation.duration=30",
                                   *realistic.overrides])  # fmt: skip
    run = cfg.build(load_model(UR5, cfg))
    res = run.simulate()
    assert res.status == "ok", res.message
    learnt = run.controller.report()["coulomb"]["coulomb"]
    assert learnt[5] == pytest.approx(0.013 * 28.0, rel=0.1), learnt
    assert float(np.max(res.e_q_norm[res.t >= 20.0])) < 3e-3


def _run(*overrides, duration=6.0):
    cfg = load_config(UR5_CONFIG, ["simulation.mode=sampled", f"simulation.duration={duration}",
                                   "simulation.plant_dt=1e-3", "reference.frequency=0.25", *overrides])  # fmt: skip
    return cfg.build(load_model(UR5, cfg))


FRICTION = 0.01 * np.array([150.0, 150.0, 150.0, 28.0, 28.0, 28.0])  # 1 % of the UR5's effort limits [N m]


def _flow(x) -> str:
    return "[" + ", ".join(f"{v:g}" for v in x) + "]"


def test_the_plants_coulomb_friction_is_learnt_and_the_error_falls():
    """A plant with Coulomb friction of 1 % of the effort limits that the model does not declare (the robustness
    matrix's friction case, on the Pinocchio plant, 8 s at 0.25 Hz): after two reversals of each joint, every c_hat is
    within 5 % of the plant's, and the error over the last 2 s is at most a third of the observer's alone."""
    out, learnt = {}, None
    for comp in ("observer", "[observer, coulomb]"):
        run = _run(f"controller.compensation={comp}", f"plant.coulomb_friction={_flow(FRICTION)}", duration=8.0)
        res = run.simulate()
        assert res.status == "ok", res.message
        out[comp] = float(np.max(res.e_q_norm[res.t >= 6.0]))
        if comp != "observer":
            learnt = np.array(run.controller.report()["coulomb"]["coulomb"])
    np.testing.assert_allclose(learnt, FRICTION, rtol=0.05)
    assert out["[observer, coulomb]"] < out["observer"] / 3, out  # measured 1.8e-4 against 8.5e-3


def test_nothing_is_learnt_where_the_plant_has_no_friction():
    """Sensor noise and masses x1.2, no friction: every c_hat stays below 1 % of the friction case's (the fit's
    significance test rejects the noise, the quadratic the mass error's smooth residual)."""
    run = _run("controller.compensation=[observer, coulomb]", "plant.mass_scale=1.2", "loop.noise_q=1e-4",
               "loop.noise_u=1e-3", "loop.seed=1")  # fmt: skip
    res = run.simulate()
    assert res.status == "ok", res.message
    learnt = np.array(run.controller.report()["coulomb"]["coulomb"])
    assert (learnt < 0.01 * FRICTION).all(), learnt


def test_the_compiled_core_learns_the_python_mechanisms_numbers():
    """Observer + coulomb in one C++ call against the Python mechanisms, tick by tick along a run with reversals
    and a plant with friction: the same F, and the same c_hat (learnt, not zero, on at least 3 of the 6 joints in 6 s
    of this fast reference)."""
    from gid_pin.control import native

    if not native.available():
        pytest.skip(native.reason())
    overrides = ("controller.compensation=[observer, coulomb]", f"plant.coulomb_friction={_flow(FRICTION)}",
                 "reference.frequency=0.5")  # fmt: skip
    fast = _run(*overrides).controller
    slow = _run(*overrides).controller
    slow = Compensated(slow.inner, slow.mechanisms, slow.friction, implementation="python")
    assert fast._core is not None and slow._core is None
    worst, q, u = compiled_against_python(fast, slow, _run(*overrides), 6000, DT)
    assert worst < 1e-10, worst
    c_fast = np.array(fast.report()["coulomb"]["coulomb"])
    c_slow = slow.mechanisms[1].c
    assert (c_slow > 0.5 * FRICTION).sum() >= 3, c_slow  # two reversals of each joint at 0.5 Hz
    np.testing.assert_allclose(c_fast, c_slow, rtol=1e-9)
    np.testing.assert_allclose(fast(6.0, q, u, fast.reference_velocity).F, slow(6.0, q, u, slow.reference_velocity).F,
                               rtol=1e-10, atol=1e-10)  # fmt: skip


@pytest.mark.parametrize("value", ["coulomb", "[coulomb, observer]", "[integral, coulomb]"])
def test_coulomb_without_the_observer_before_it_is_a_config_error(value):
    with pytest.raises(ConfigError, match="controller.compensation=.*: expected coulomb after observer"):
        load_config(UR5_CONFIG, [f"controller.compensation={value}"]).compensation()


def test_the_mechanism_reads_the_observer_it_was_given():
    run = _run("controller.compensation=[observer, coulomb]")
    obs, learnt = run.controller.mechanisms
    assert isinstance(learnt, ReversalCoulomb) and learnt.observer is obs and learnt.model
