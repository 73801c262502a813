"""The optimised excitation (gid_pin.studies.optimal_excitation.py, Swevers et al. 1997): it lowers the condition
number of the base regressor along the trajectory, stays inside the same limits and at rest at both ends, and a fit
from noisy data of it is closer to the plant's base parameters than one from the random draw it started at."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT
from test_identify import HEAVY, HEAVY_PLANT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.config.reference import self_collision
from gid_pin.dynamics import base_parameters as bp
from gid_pin.reference.excitation import grid_of
from gid_pin.studies import identify as idf
from gid_pin.studies.optimal_excitation import optimise, regressor_condition


def _config(coefficients=None):
    cfg = load_config(ROOT / "configs" / "ur5.yaml", ["simulation.mode=sampled", "simulation.duration=10",
                                                       "simulation.log_interval=0.001", *HEAVY_PLANT])
    cfg.data["reference"] = {"type": "excitation", "seed": 0}
    if coefficients is not None:
        cfg.data["reference"]["coefficients"] = coefficients
    cfg.validate_structure()
    return cfg


@pytest.fixture(scope="module")
def runs():
    """The UR5's excitation of seed 0 as drawn and optimised (as gid-sim identify --optimise does: the draw's
    coefficients optimised, the run given them), each run on a plant with bodies x1.2 (10 s)."""
    out = {}
    cfg = _config()
    robot = load_model(gp.find_robot("ur5").urdf, cfg)
    built = cfg.build(robot)
    drawn = built.controller.reference
    opt = optimise(drawn, robot, collides=self_collision(robot, drawn.start)[0])
    for optimised, c in ((False, None), (True, {"a": opt.raw[0].tolist(), "b": opt.raw[1].tolist()})):
        cfg = _config(c)
        built = cfg.build(robot)
        res = built.simulate()
        assert res.status == "ok", res.message
        out[optimised] = (built.controller.reference, res, robot)
    out["optimum"] = opt
    return out


def test_it_lowers_the_condition_number_inside_the_same_limits(runs):
    """cond(W_b) of the optimised excitation below half the draw's (measured 48.9 -> 9.2), the same start, at rest
    at both ends, inside the draw's room and speed on the fine grid."""
    drawn, _, robot = runs[False]
    opt, given = runs["optimum"], runs[True][0]
    assert opt.condition < 0.5 * regressor_condition(drawn, robot), (opt.condition, opt.condition_start)
    assert opt.condition_start == pytest.approx(regressor_condition(drawn, robot), rel=1e-9)
    assert opt.condition == pytest.approx(regressor_condition(opt, robot), rel=1e-9)
    grid = grid_of(opt.duration)  # the run given the coefficients follows the optimum itself
    np.testing.assert_allclose(given.samples(grid), opt.samples(grid), rtol=0, atol=1e-12)
    room, vmax = drawn.limits
    S = opt.samples(grid_of(opt.duration))
    assert np.all(np.abs(S[:, 0] - opt.start) <= room * (1 + 1e-9))
    assert np.all(np.abs(S[:, 1]) <= vmax * (1 + 1e-9))
    for t in (0.0, opt.duration):
        s = opt(t)
        np.testing.assert_allclose(s.q, drawn.start, atol=1e-12)
        np.testing.assert_allclose(s.qd, 0.0, atol=1e-12)


def test_a_fit_from_noisy_data_of_it_is_closer_to_the_plant(runs):
    """Sensor noise added to the logs (sigma_q 1e-4 rad, sigma_u 1e-3 rad/s, three draws), the base fit with the
    Savitzky-Golay derivative: the optimised excitation's base parameters closer to the plant's (scaled by their
    columns at random states, the largest error over the largest parameter: measured 7.3e-3 against 1.75e-2)."""
    robot = runs[False][2]
    n = robot.nv
    b = bp.base_parameters(robot)
    theta0 = bp.urdf_parameters(robot)
    plant = b.reduce(np.concatenate([1.2 * theta0[: 10 * n], *(HEAVY[k] for k in HEAVY)]))
    model = bp.rigid_body_model(robot)
    W = np.vstack([bp.regressor(robot, model, model.createData(), x, v, a)
                   for x, v, a in np.random.default_rng(5).uniform(-3, 3, (30, 3, n))])[:, b.base]  # fmt: skip
    scale = np.linalg.norm(W, axis=0)
    error = {}
    for optimised in (False, True):
        res = runs[optimised][1]
        e = []
        for trial in range(3):
            rng = np.random.default_rng(10 + trial)
            noisy = gp.SimulationResult(**{**res.__dict__, "q": res.q + rng.normal(0, 1e-4, res.q.shape),
                                           "u": res.u + rng.normal(0, 1e-3, res.u.shape)})  # fmt: skip
            ident = idf.fit(noisy, robot, acceleration="savgol", inertial="base", min_speed=0.2)
            theta = np.concatenate([theta0[: 10 * n] + ident.inertial.ravel(),
                                    *[[getattr(f, k) for f in ident.joints.values()] for k in HEAVY]])  # fmt: skip
            e.append(np.max(np.abs(b.reduce(theta) - plant) * scale) / np.max(np.abs(plant) * scale))
        error[optimised] = float(np.mean(e))
    assert error[True] < 0.7 * error[False], error


def test_reference_coefficients_are_checked_in_one_line():
    cfg = load_config(ROOT / "configs" / "ur5.yaml", [])
    robot = load_model(gp.find_robot("ur5").urdf, cfg)
    for bad, match in (("yes", r"reference.coefficients: expected a mapping \{a, b\} of 6 rows"),
                       ({"a": [[1.0]] * 5, "b": [[1.0]] * 5}, r"reference.coefficients.a: expected 6 rows"),
                       ({"a": [[1.0]] * 6, "b": [[0.0, 1.0]] * 6}, r"a and b of the same shape")):  # fmt: skip
        cfg.data["reference"] = {"type": "excitation", "coefficients": bad}
        cfg.cache.clear()
        with pytest.raises(gp.GIDError, match=match):
            cfg.build(robot)


def test_where_the_optimum_touches_it_goes_back_toward_the_draw(runs):
    """A ``collides`` that calls any trajectory farther than 40 % of the optimum's largest departure from the draw
    a collision: the result is the first of s = 1, 0.9, ... of the way that is not (3 iterations: the optimum is
    only a few steps away)."""
    drawn, _, robot = runs[False]
    grid = grid_of(drawn.duration)
    base = drawn.samples(grid)[:, 0]
    free = optimise(drawn, robot, iterations=3)
    reach = np.max(np.abs(free.samples(grid)[:, 0] - base))
    assert reach > 0.05 and free.backtracked == 1.0

    def collides(times, xs):
        far = np.max(np.abs(xs - base), axis=1) > 0.4 * reach
        return f"too far at t = {times[np.argmax(far)]:.3f} s" if far.any() else None

    out = optimise(drawn, robot, iterations=3, collides=collides)
    assert 0.0 < out.backtracked < 1.0 and collides(grid, out.samples(grid)[:, 0]) is None, out.backtracked
    assert out.condition < out.condition_start
