"""
The 3D view's robot, read from the URDF by pinocchio: its body tree and its live poses.

Pure Python (numpy, pinocchio), no ROS, no web. The page draws each joint as two nested
groups of the three.js scene: the joint's fixed origin in its parent, then the joint's own
motion, with the link's visual cylinders inside. Per joint state only the motions change
(:meth:`RobotView.motions`), so a tab gets 12 small rotations per update, not 12 poses.
Frames are the URDF's: the root is ``base_link`` (REP 103, z up), lengths in m.

>>> from hubo_description.urdf import robot_urdf
>>> view = RobotView(robot_urdf())
>>> [body.name for body in view.bodies][:3], view.bodies[1].parent
(['l_hip_yaw', 'l_hip_roll', 'l_hip_pitch'], 0)
"""

import dataclasses

from hubo_description import registry
from hubo_description.model import load_model
import numpy as np
import pinocchio as pin

_FCL = getattr(pin, 'coal', None) or pin.hppfcl     # pinocchio 3 calls coal hppfcl

# three.js cylinders lie along their y axis, URDF cylinders along z: a quarter turn about x.
Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@dataclasses.dataclass(frozen=True)
class Cylinder:
    """A visual cylinder of a link: ``radius``, ``length`` [m], pose in the joint frame."""

    radius: float
    length: float
    rotation: np.ndarray        # 3x3, of a three.js (y-axis) cylinder
    position: np.ndarray        # (3,) [m]


@dataclasses.dataclass(frozen=True)
class Body:
    """
    A joint of the URDF and the link it moves.

    ``parent``: the index in :attr:`RobotView.bodies` of the parent body, -1 for ``base_link``;
    ``rotation``/``position``: the joint's origin in the parent body's frame (its URDF
    ``<origin>``, fixed joints folded in); ``leg``: ``left``, ``right`` or ``''``.
    """

    name: str
    parent: int
    rotation: np.ndarray
    position: np.ndarray
    cylinders: tuple
    leg: str
    soles: tuple = ()           # positions (3,) [m] of the REP 120 sole frames it carries


class RobotView:
    """The URDF's bodies, and where they are for a joint state (pinocchio's kinematics)."""

    def __init__(self, urdf_text):
        """Parse ``urdf_text`` (a URDF document); ValueError if pinocchio cannot build it."""
        try:
            self.model = pin.buildModelFromXML(urdf_text)
            geometry = pin.buildGeomFromUrdfString(self.model, urdf_text,
                                                   pin.GeometryType.VISUAL)
        except (RuntimeError, ValueError) as exc:
            raise ValueError(f'the URDF cannot be read: {exc}') from None
        self.data = self.model.createData()
        prefixes = {load_model().leg(leg).prefix: leg for leg in registry.LEGS}
        visuals = {}
        for obj in geometry.geometryObjects:
            if isinstance(obj.geometry, _FCL.Cylinder):
                visuals.setdefault(obj.parentJoint, []).append(Cylinder(
                    float(obj.geometry.radius), 2.0 * float(obj.geometry.halfLength),
                    obj.placement.rotation @ Y_UP_TO_Z_UP, obj.placement.translation.copy()))
        self.soles = {leg: self.model.getFrameId(p + registry.SOLE_FRAME_SUFFIX)
                      for p, leg in prefixes.items()}
        soles = {}
        for frame in self.soles.values():
            soles.setdefault(self.model.frames[frame].parentJoint, []).append(
                self.model.frames[frame].placement.translation.copy())
        self.bodies = tuple(
            Body(self.model.names[j], self.model.parents[j] - 1,
                 self.model.jointPlacements[j].rotation.copy(),
                 self.model.jointPlacements[j].translation.copy(), tuple(visuals.get(j, ())),
                 next((leg for p, leg in prefixes.items() if self.model.names[j].startswith(p)),
                      ''), tuple(soles.get(j, ())))
            for j in range(1, self.model.njoints))
        self._index = {body.name: self.model.joints[k + 1].idx_q
                       for k, body in enumerate(self.bodies)}

    def configuration(self, names, positions):
        """Return pinocchio's q for joint ``names`` at ``positions`` [rad] (others: 0)."""
        q = pin.neutral(self.model)
        for name, x in zip(names, positions):
            k = self._index.get(name)
            if k is not None:
                q[k] = x
        return q

    def pose(self, q):
        """Return ``(motions(q), feet(q))`` from one forward kinematics pass (the page's tick)."""
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        motions = [(self.model.jointPlacements[j].actInv(self.data.liMi[j])).rotation
                   for j in range(1, self.model.njoints)]
        feet = {leg: self.data.oMf[frame].translation.copy()
                for leg, frame in self.soles.items()}
        return motions, feet

    def motions(self, q):
        """Return each body's joint motion for ``q``: 3x3 rotations in its origin's frame."""
        return self.pose(q)[0]

    def standing_height(self):
        """Return the height [m] of base_link over the ground with straight legs (q = 0)."""
        return -min(p[2] for p in self.feet(pin.neutral(self.model)).values())

    def feet(self, q):
        """Return ``{leg: sole position (3,) [m] in base_link}`` for ``q``."""
        return self.pose(q)[1]
