"""Self-collision along a joint trajectory, from the URDF's ``<collision>`` geometry (Pinocchio's GeometryModel
and its collision library): which pair of links first touches, and when.

The pairs checked are every pair of geometries on two joints that are neither the same nor parent and child (a
joint's two links touch at the joint by design), and that do not touch at a reference pose (``start``: touching
there is taken as the design's too, as an SRDF's disabled pairs would say).  Locked joints' links (the Panda's
fingers) belong to the joint they are fixed to.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .model import RobotModel


@dataclass
class Collision:
    """The first sample in collision: its index and the names of the geometries that touch there."""

    index: int
    pairs: list[tuple[str, str]]

    def describe(self) -> str:
        return ", ".join(f"{a} with {b}" for a, b in self.pairs)


class SelfCollision:
    """The URDF's collision geometry of ``robot`` (raises :class:`ValueError` with the reason where it has none or
    its meshes are not found), with the pairs that :func:`first` checks."""

    def __init__(self, robot: RobotModel, start: np.ndarray | None = None):
        source = str(robot.source)
        # the URDF's folder (relative mesh paths), and each package folder and its parent (package://NAME/...)
        dirs = [os.path.dirname(source), *(d for p in robot.package_dirs for d in (str(p), os.path.dirname(str(p))))]
        try:
            geom = pin.buildGeomFromUrdf(robot.model, source, pin.GeometryType.COLLISION, package_dirs=dirs)
        except (ValueError, RuntimeError) as exc:
            raise ValueError(f"the URDF's collision geometry could not be loaded ({exc})") from None
        if geom.ngeoms < 2:
            raise ValueError("the URDF declares no collision geometry")
        self.robot, self.geom = robot, geom
        model = robot.model
        geom.addAllCollisionPairs()
        pairs = []
        for cp in geom.collisionPairs:
            j1, j2 = geom.geometryObjects[cp.first].parentJoint, geom.geometryObjects[cp.second].parentJoint
            if j1 != j2 and model.parents[j1] != j2 and model.parents[j2] != j1:
                pairs.append(cp)
        geom.removeAllCollisionPairs()
        for cp in pairs:
            geom.addCollisionPair(cp)
        self.data, self.gdata = model.createData(), geom.createData()
        if start is not None:
            touching = self._touching(np.asarray(start, dtype=float))
            for k in sorted(touching, reverse=True):
                geom.removeCollisionPair(geom.collisionPairs[k])
            self.gdata = geom.createData()
        self.pairs = len(geom.collisionPairs)

    def _touching(self, x: np.ndarray) -> list[int]:
        pin.computeCollisions(self.robot.model, self.data, self.geom, self.gdata, self.robot.configuration(x), False)
        return [k for k, r in enumerate(self.gdata.collisionResults) if r.isCollision()]

    def first(self, xs: np.ndarray) -> Collision | None:
        """The first of the joint coordinates ``xs`` (rows) at which a pair touches, or None."""
        names = [g.name for g in self.geom.geometryObjects]
        for i, x in enumerate(np.asarray(xs, dtype=float)):
            hit = self._touching(x)
            if hit:
                cps = [self.geom.collisionPairs[k] for k in hit]
                return Collision(i, [(names[cp.first], names[cp.second]) for cp in cps])
        return None


__all__ = ["Collision", "SelfCollision"]
