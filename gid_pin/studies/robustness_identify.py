"""The robustness matrix with each case's arm identified first (``gid-sim robustness --identify``).

What the issue "What the URDF does not say" asks of a user: identify the arm from its own runs, then control it with
that model.  Here every case's plant (its masses, payload, armature, friction, rate, noise, delay, saturation: the
case's overrides without its events, the push and the pick-up, which no identification of the arm sees) is
identified as ``gid-sim identify --consistent`` does (:func:`gid_pin.studies.identify_run.identify`: the config's
controller along two excitations, a task config's computed torque, the bodies fitted physically consistent, the
joints' armature, viscous and Coulomb friction), and every controller of that case is given the file
(``robot.identified``).  Cases whose arm is the same (the nominal one, the push) share one identification.  A case
whose identification fails is a failed outcome of each of its cells, with the identification's message; nothing of
it runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from .executors import guarded
from .identify_run import IdentifyOptions, identified_text, identify
from .inputs import InputFiles
from .robustness import Case, RobustnessOutcome, RobustnessSpec, run_cell

#: the identification the matrix runs (gid-sim identify --consistent, its other defaults)
MATRIX_IDENTIFY = IdentifyOptions(inertial="consistent")


@dataclass(frozen=True)
class IdentifySpec:
    """One identification of the matrix: an arm, the cases that share it; plain data, so it pickles to any worker."""

    index: int
    urdf: str
    config: str
    overrides: tuple[str, ...]  #: the user's --set, the engine, then the case's arm (its events left out)
    cases: tuple[str, ...]
    options: IdentifyOptions = MATRIX_IDENTIFY
    files: InputFiles | None = field(default=None, repr=False)

    def failed(self, message: str) -> IdentifyOutcome:
        return IdentifyOutcome(self.index, self.cases, None, message)


@dataclass
class IdentifyOutcome:
    index: int
    cases: tuple[str, ...]
    text: str | None  #: identified.yaml's text (None: the identification failed)
    message: str = ""  #: why it failed
    held_out: float | None = None  #: the held-out excitation's torque error, RMS over RMS
    wall_s: float | None = None
    joints: dict[str, dict[str, float]] = field(default_factory=dict)  #: armature, viscous, coulomb per joint

    def summary(self) -> dict[str, Any]:
        return {"cases": list(self.cases), "identified": self.text is not None, "message": self.message,
                "held_out_relative_rms_error": self.held_out, "wall_time_s": self.wall_s, "joints": self.joints}


def identify_specs(urdf: str, config: str, case_list: Sequence[Case], overrides: Sequence[str] = (),
                   engine: str | None = None, files: InputFiles | None = None,
                   options: IdentifyOptions = MATRIX_IDENTIFY) -> list[IdentifySpec]:  # fmt: skip
    """One identification per distinct arm among ``case_list`` (the base overrides as
    :func:`gid_pin.studies.robustness.make_specs` makes them, then the case's, without its events)."""
    base = [*overrides, "simulation.mode=sampled", *([f"plant.engine={engine}"] if engine is not None else [])]
    arms: dict[tuple[str, ...], list[str]] = {}
    for case in case_list:
        arms.setdefault(tuple(base + list(case.overrides)), []).append(case.name)
    return [IdentifySpec(k, urdf, config, arm, tuple(names), options, files)
            for k, (arm, names) in enumerate(arms.items())]  # fmt: skip


def identify_cell(spec: IdentifySpec) -> IdentifyOutcome:
    """Identify one arm (the worker function; top level so it pickles)."""
    if spec.files is None:
        urdf, config, overrides = spec.urdf, spec.config, list(spec.overrides)
    else:
        urdf, config, copies = spec.files.materialise()
        overrides = [*spec.overrides, *copies]
    run = identify(urdf, config, overrides, spec.options)
    joints = {j: {"armature": f.armature, "viscous": f.viscous, "coulomb": f.coulomb}
              for j, f in run.ident.joints.items()}  # fmt: skip
    return IdentifyOutcome(spec.index, spec.cases, identified_text(run, {"cases": list(spec.cases)}), "",
                           float(run.ident.validation["relative_rms_error"]), run.wall_s, joints)  # fmt: skip


def given_identified(specs: Sequence[RobustnessSpec], outcomes: Sequence[IdentifyOutcome]
                     ) -> tuple[list[RobustnessSpec], dict[int, RobustnessOutcome]]:  # fmt: skip
    """The cells with their case's identified.yaml, and the outcomes of the cells whose case's identification
    failed (by the cell's index: they do not run)."""
    by_case = {c: o for o in outcomes for c in o.cases}
    ready, failed = [], {}
    for s in specs:
        o = by_case[s.case]
        if o.text is None:
            failed[s.index] = s.failed(f"the case's identification: {o.message}")
        else:
            ready.append(replace(s, identified=o.text))
    return ready, failed


def run_identified(pool, specs: Sequence[RobustnessSpec], id_specs: Sequence[IdentifySpec]
                   ) -> tuple[list[RobustnessOutcome], list[IdentifyOutcome]]:  # fmt: skip
    """The matrix identified first, on an executor (``pool.map``): the identifications of ``id_specs``, then every
    cell of ``specs`` with its case's file; the outcomes in the order of ``specs`` (a cell whose case's
    identification failed: its failed outcome), and the identifications'."""
    identified = pool.map(guarded(identify_cell), list(id_specs))
    ready, failed = given_identified(specs, identified)
    ran = {o.index: o for o in pool.map(guarded(run_cell), ready)}
    return [ran.get(s.index) or failed[s.index] for s in specs], identified


__all__ = ["IdentifyOutcome", "IdentifySpec", "MATRIX_IDENTIFY", "given_identified", "identify_cell",
           "identify_specs", "run_identified"]  # fmt: skip
