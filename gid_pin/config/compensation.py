"""The config keys of a compensation (``controller.compensation`` and its gains), and the wrapped controller.

A small parser of its own (STYLE.md: a config section that grows a family gets one), with the error
reporting of :class:`gid_pin.config.base.ConfigData`.  What the keys mean is in
:mod:`gid_pin.control.compensation`; the defaults were chosen by the robustness matrix
(docs/robustness.md, "Model error").
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from ..control.compensation import (
    COMPENSATIONS,
    AdaptivePayload,
    Compensated,
    IntegralAction,
    ModelFriction,
    MomentumObserver,
    ReversalCoulomb,
)
from ..control.compensation.friction import COULOMB_ON
from ..control.guards import servo_bandwidth
from ..errors import ConfigWarning
from .base import is_task

#: the controller keys this module reads
KEYS = ("compensation", "observer_gain", "observer_filter", "integral_gain", "model_friction", "coulomb_velocity",
        "coulomb_on", "adaptation_gain", "adapted_parameters")
#: gamma [1/s] of the adaptive estimate (normalised gradient)
DEFAULT_ADAPTATION_GAIN = 20.0
#: the sampled mode's default mechanism (the continuous mode has none: it simulates the controller's own model)
DEFAULT_SAMPLED = ("observer", "coulomb")
#: K_O [1/s] of the momentum observer, and the bandwidth [1/s] of its output low pass
DEFAULT_OBSERVER_GAIN = 100.0
DEFAULT_OBSERVER_FILTER = 200.0


@dataclass(frozen=True)
class CompensationSpec:
    """What a config asks of the compensation."""

    mechanisms: tuple[str, ...] = ()  #: names from :data:`~gid_pin.control.compensation.MECHANISMS`, in order
    observer_gain: float = DEFAULT_OBSERVER_GAIN  #: K_O [1/s]
    observer_filter: float | None = DEFAULT_OBSERVER_FILTER  #: the output low pass [1/s] (None: none)
    integral_gain: float | None = None  #: K_I [1/s^3]; None: omega^3 / 16 of the servo-constraint
    adaptation_gain: float = DEFAULT_ADAPTATION_GAIN  #: gamma [1/s] of ``adaptive``
    adapted_parameters: str = "mass"  #: ``mass`` (a point payload) or ``all`` (the body's ten parameters)
    model_friction: bool = True  #: the URDF's <dynamics damping friction> in the controller's model
    coulomb_velocity: float = 1e-2  #: the tanh smoothing of the model's Coulomb friction [rad/s or m/s]
    coulomb_on: str = "reference"  #: the model's Coulomb friction at q_r_dot (reference) or u (measured: in task space)

    @property
    def active(self) -> bool:
        return bool(self.mechanisms) or self.model_friction


def spec(cfg, opt) -> CompensationSpec:
    """The compensation of ``cfg`` in the mode of ``opt`` (:class:`gid_pin.sim.options.SimulationOptions`), parsed
    once per mode (its warning is said once)."""
    cache = cfg.cache.setdefault("compensation", {})
    if opt.mode not in cache:
        cache[opt.mode] = parse(cfg, opt.mode == "sampled")
    return cache[opt.mode]


def parse(cfg, sampled: bool) -> CompensationSpec:
    """The controller section's compensation keys of ``cfg`` (a :class:`gid_pin.config.base.ConfigData`)."""
    c = cfg.section("controller")
    key = "controller."
    raw = c.get("compensation")
    if raw is None:
        names = DEFAULT_SAMPLED if sampled else ()
    else:
        items = raw if isinstance(raw, list) else [raw]
        if not items or not all(isinstance(x, str) and x in COMPENSATIONS for x in items):
            raise cfg.error(key + "compensation", f"one of {', '.join(COMPENSATIONS)}, or a list of them", raw)
        if len(set(items)) != len(items) or ("none" in items and len(items) > 1):
            raise cfg.error(key + "compensation", "each mechanism once, and none alone", raw)
        if "observer" in items and "adaptive" in items:
            raise cfg.error(key + "compensation", "observer or adaptive, not both (adaptive runs its own observer)",
                            raw)  # fmt: skip
        if "coulomb" in items and ("observer" not in items or items.index("coulomb") < items.index("observer")):
            raise cfg.error(key + "compensation", "coulomb after observer (it learns from the observer's residual)",
                            raw)  # fmt: skip
        names = tuple(x for x in items if x != "none")
        if names and not sampled:  # the continuous mode simulates the controller's own model: nothing to estimate
            warnings.warn(f"{cfg.file}: controller.compensation: {', '.join(names)} acts in the sampled mode only "
                          "(a discrete-time estimator run once per tick); this continuous run has none",
                          ConfigWarning, stacklevel=3)  # fmt: skip
            names = ()
    kw = {}
    for name, unit in (("observer_gain", "[1/s]"), ("observer_filter", "[1/s]"), ("integral_gain", "[1/s^3]"),
                       ("coulomb_velocity", "[rad/s or m/s]"), ("adaptation_gain", "[1/s]")):  # fmt: skip
        if name in c:
            v = c[name]
            if name == "observer_filter" and (v is None or v == "none"):
                kw[name] = None
                continue
            kw[name] = cfg.number(v, key + name, positive=True, unit=unit)
    if "adapted_parameters" in c:
        v = c["adapted_parameters"]
        if v not in ("mass", "all"):
            raise cfg.error(key + "adapted_parameters", "mass (a point payload) or all (the ten parameters)", v)
        kw["adapted_parameters"] = v
    # the default per space: a joint reference's q_r_dot, but in task space J_# x_r_dot, which has no part along the
    # self-motion the objectives move (the FR3 through libfranka, identified: 2.7e-4 m at it, 7.9e-5 at u)
    kw["coulomb_on"] = "measured" if is_task(cfg) else "reference"
    if "coulomb_on" in c:
        v = c["coulomb_on"]
        if v not in COULOMB_ON:
            raise cfg.error(key + "coulomb_on", f"one of {', '.join(COULOMB_ON)} (the velocity of the model's Coulomb "
                            "friction: q_r_dot or u)", v)  # fmt: skip
        kw["coulomb_on"] = v
    if "model_friction" in c:
        v = c["model_friction"]
        if not isinstance(v, bool):
            raise cfg.error(key + "model_friction", "true or false", v)
        kw["model_friction"] = v
    kw["model_friction"] = kw.get("model_friction", True) and sampled  # the continuous mode's plant has no friction
    return CompensationSpec(names, **kw)


def integral_gain(spec: CompensationSpec, a1: float, a2: float) -> float:
    """K_I: the spec's, or omega^3 / 16 (a margin inside the Routh bound 2 omega^3 that the GID loop needs)."""
    if spec.integral_gain is not None:
        return spec.integral_gain
    return servo_bandwidth(a1, a2) ** 3 / 16.0


def wrap(controller, spec: CompensationSpec, a1: float, a2: float):
    """The controller with the spec's friction and mechanisms (:class:`Compensated`), or itself with neither."""
    robot = controller.robot
    friction = ModelFriction.of(robot, spec.coulomb_velocity, spec.coulomb_on) if spec.model_friction else None
    mechanisms = []
    for name in spec.mechanisms:
        if name == "observer":
            mechanisms.append(MomentumObserver(robot, spec.observer_gain, spec.observer_filter))
        elif name == "coulomb":
            observer = next(m for m in mechanisms if isinstance(m, MomentumObserver))
            mechanisms.append(ReversalCoulomb(robot, observer, spec.coulomb_velocity))
        elif name == "integral":
            mechanisms.append(IntegralAction(robot, integral_gain(spec, a1, a2)))
        elif name == "adaptive":
            mechanisms.append(AdaptivePayload(robot, spec.observer_gain, spec.observer_filter, spec.adaptation_gain,
                                              estimate=spec.adapted_parameters))  # fmt: skip
    if not mechanisms and friction is None:
        return controller
    return Compensated(controller, mechanisms, friction)


__all__ = ["CompensationSpec", "DEFAULT_OBSERVER_FILTER", "DEFAULT_OBSERVER_GAIN", "DEFAULT_SAMPLED", "KEYS",
           "integral_gain", "parse", "spec", "wrap"]  # fmt: skip
