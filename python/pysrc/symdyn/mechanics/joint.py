"""Joints as sympy.physics.mechanics has them: ``PinJoint``, ``PrismaticJoint``, ``CylindricalJoint``,
``PlanarJoint``, ``SphericalJoint`` and ``WeldJoint``. Each orients the child's joint frame (its
*interframe*) from the parent's, places the child's joint point relative to the parent's, sets the
velocities sympy sets, and gives its coordinates, speeds and kinematic differential equations
``u - q' = 0``.

A joint point is a point fixed in its body (a ``Point``, or a ``Vector`` from the mass centre); an
interframe is a frame fixed in its body (a ``ReferenceFrame``, or a ``Vector`` its x axis is aligned
with). A particle has no frame: its interframe is made for it (``<joint>_<body>_frame``).

symdyn's frames form a tree, where sympy's may form any graph. When the child's interframe is not its
body's frame, the joint's motion is given to a frame of its own between the two interframes, and the
child's tree of fixed frames is hung from it, so that the child's interframe coincides with it.
Everything they imply runs in Rust.
"""

from abc import ABC, abstractmethod

import sympy as sp
from sympy.utilities.exceptions import sympy_deprecation_warning
from sympy.core.function import AppliedUndef
from sympy.physics.vector import dynamicsymbols

from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from ..vector.vector import Vector
from .body_base import BodyBase


def _is_coordinate(x):
    t = dynamicsymbols._t
    if isinstance(x, AppliedUndef) and x.args == (t,):
        return True
    return isinstance(x, sp.Derivative) and isinstance(x.expr, AppliedUndef) and x.expr.args == (t,)


def _frame_of(body):
    return getattr(body, "frame", None)


class Joint(ABC):
    """What every joint shares: its bodies, joint points and interframes, coordinates and speeds."""

    def __init__(self, name, parent, child, coordinates=None, speeds=None, parent_point=None, child_point=None,
                 parent_interframe=None, child_interframe=None, parent_axis=None, child_axis=None,
                 parent_joint_pos=None, child_joint_pos=None):
        if not isinstance(name, str):
            raise TypeError("Supply a valid name.")
        for b in (parent, child):
            if not isinstance(b, BodyBase):
                raise TypeError(f"a joint joins bodies (RigidBody or Particle), not {type(b).__name__}")
        if parent_axis is not None or child_axis is not None:
            sympy_deprecation_warning(
                "The parent_axis and child_axis arguments of the joints are deprecated: give "
                "parent_interframe and child_interframe.", deprecated_since_version="1.12",
                active_deprecations_target="deprecated-mechanics-joint-axis", stacklevel=4)
            # An axis is an interframe aligned with it, as in sympy.
            parent_interframe = parent_axis if parent_interframe is None else parent_interframe
            child_interframe = child_axis if child_interframe is None else child_interframe
        if parent_joint_pos is not None or child_joint_pos is not None:
            sympy_deprecation_warning(
                "The parent_joint_pos and child_joint_pos arguments of the joints are deprecated: give "
                "parent_point and child_point.", deprecated_since_version="1.12",
                active_deprecations_target="deprecated-mechanics-joint-pos", stacklevel=4)
            parent_point = parent_joint_pos if parent_point is None else parent_point
            child_point = child_joint_pos if child_point is None else child_point
        self._name = name
        self._parent, self._child = parent, child
        self._coordinates = self._generate_coordinates(coordinates)
        self._speeds = self._generate_speeds(speeds)
        _check_distinct(list(self._coordinates) + list(self._speeds))
        self._kdes = self._generate_kdes()
        self._parent_interframe = self._locate_joint_frame(parent, parent_interframe)
        self._child_interframe = self._locate_joint_frame(child, child_interframe)
        self._parent_axis = self._given_axis(parent_axis, parent, self._parent_interframe)
        self._child_axis = self._given_axis(child_axis, child, self._child_interframe)
        self._parent_point = self._locate_joint_pos(parent, parent_point, self._parent_interframe)
        self._child_point = self._locate_joint_pos(child, child_point, self._child_interframe)
        self._orient_frames()
        self._set_angular_velocity()
        self._set_linear_velocity()

    # --- what each joint says ---------------------------------------------------------------------
    @abstractmethod
    def _generate_coordinates(self, coordinates):
        """The joint's coordinates (a Matrix), generated where not given."""

    @abstractmethod
    def _generate_speeds(self, speeds):
        """The joint's speeds (a Matrix), generated where not given."""

    @abstractmethod
    def _orient_frames(self):
        """Orients the child's interframe from the parent's."""

    def _set_angular_velocity(self):
        """Sets the child interframe's angular velocity in the parent's (the joints here set it
        with the orientation)."""

    @abstractmethod
    def _set_linear_velocity(self):
        """Places the joint points and sets their velocities and the child's mass centre's."""

    def _generate_kdes(self):
        t = dynamicsymbols._t
        kdes = [u - q.diff(t) for q, u in zip(self._coordinates, self._speeds)]
        return sp.Matrix(kdes) if kdes else sp.Matrix(0, 1, [])

    # --- the parts ---------------------------------------------------------------------------------
    def _fill_coordinate_list(self, coordinates, n_coords, label="q", offset=0, number_single=False):
        """``n_coords`` coordinates (or speeds): those given, and ``<label><i>_<joint>`` (or
        ``<label>_<joint>`` for a single one, unless ``number_single``) where ``None`` or nothing is given."""
        if coordinates is None:
            given = []
        elif isinstance(coordinates, (list, tuple, sp.MatrixBase)):
            given = list(coordinates)
        else:
            given = [coordinates]
        if len(given) > n_coords or (given and len(given) < n_coords):
            raise ValueError(f"{type(self).__name__} {self._name}: {n_coords} {'coordinates' if label == 'q' else 'speeds'}"
                             f" are needed, not {len(given)}")
        given = given + [None] * (n_coords - len(given))
        out = []
        for i, x in enumerate(given):
            if x is None:
                if n_coords == 1 and not number_single:
                    x = dynamicsymbols(f"{label}_{self._name}")
                else:
                    x = dynamicsymbols(f"{label}{i + offset}_{self._name}")
            elif not _is_coordinate(x):
                raise TypeError(f"{type(self).__name__} {self._name}: {x} is not a function of time (a dynamicsymbol)")
            out.append(x)
        return sp.Matrix(out)

    def _locate_joint_frame(self, body, interframe):
        frame = _frame_of(body)
        if interframe is None:
            if frame is not None:
                return frame
            return ReferenceFrame(f"{self._name}_{body.name}_frame")
        if isinstance(interframe, Vector):
            if frame is None:
                raise TypeError(f"a Particle's interframe is a ReferenceFrame, not a Vector: {interframe}")
            return self._create_aligned_interframe(body, interframe, frame_name=f"{self._name}_{body.name}_int_frame")
        if not isinstance(interframe, ReferenceFrame):
            raise TypeError(f"an interframe is a ReferenceFrame or a Vector, not {type(interframe).__name__}")
        if frame is not None and interframe is not frame:
            try:
                w = interframe.ang_vel_in(frame)
            except ValueError:
                raise ValueError(f"the interframe {interframe} is not oriented relative to {body.name}'s frame "
                                 f"{frame}") from None
            if w != 0:
                raise ValueError(f"the interframe {interframe} turns relative to {body.name}'s frame {frame}: an "
                                 "interframe is fixed in its body")
        if interframe is not frame:
            body.masscenter.set_vel(interframe, 0)  # fixed in its body
        return interframe

    def _locate_joint_pos(self, body, joint_pos, interframe):
        if joint_pos is None:
            return body.masscenter
        frame = _frame_of(body) or interframe
        if isinstance(joint_pos, Vector):
            point = body.masscenter.locatenew(f"{self._name}_{body.name}_joint", joint_pos)
        elif isinstance(joint_pos, Point):
            point = joint_pos
        else:
            raise TypeError(f"a joint point is a Point or a Vector from the mass centre, not {type(joint_pos).__name__}")
        try:
            r = point.pos_from(body.masscenter)
        except ValueError:
            raise ValueError(f"the joint point {point} is not located relative to {body.name}'s mass centre") from None
        if r.dt(frame) != 0:
            raise ValueError(f"the joint point {point} moves relative to {body.name}: a joint point is fixed in its body")
        return point

    @staticmethod
    def _create_aligned_interframe(frame, align_axis, frame_axis=None, frame_name=None):
        """A frame fixed in ``frame`` (a frame or a rigid body's) turned so that its ``frame_axis``
        (default: its x) points along ``align_axis``: a rotation about ``frame_axis x align_axis``, or
        ``frame`` itself when they already agree. When they are opposite the turn is by pi about an
        axis perpendicular to ``align_axis`` chosen from its measure numbers in ``frame``, as sympy
        chooses it (``align x frame.x`` with all three nonzero; else the unit vector of a zero one,
        preferring z, then y, then x)."""
        if isinstance(frame, BodyBase):
            frame = frame.frame
        if frame_axis is None:
            frame_axis = frame.x
        if frame_name is None:
            base = frame.name[:-6] if frame.name.endswith("_frame") else frame.name
            frame_name = f"{base}_int_frame"
        a, b = frame_axis.normalize(), align_axis.normalize()
        axis = a.cross(b)
        c = sp.simplify(a.dot(b))
        if axis == 0 and c == 1:
            return frame
        if axis == 0:
            x, y, z = (sp.simplify(v) != 0 for v in align_axis.to_matrix(frame))
            if x and y and z:
                axis = align_axis.cross(frame.x)
            elif x:
                axis = frame.y if z else frame.z
            else:
                axis = frame.x if y else frame.y
            angle = sp.pi
        else:
            angle = sp.acos(c)
        out = ReferenceFrame(frame_name)
        out.orient_axis(frame, axis, angle)
        out.set_ang_vel(frame, 0 * axis)
        return out

    def _hang_child(self, motion):
        """Orients the child's interframe from the parent's by ``motion(frame, parent)`` (which orients
        ``frame`` from ``parent`` and sets its angular velocity). An interframe fixed in a tree of the
        child's frames is first made that tree's root (every relation in it kept), so that the tree
        hangs from the parent's."""
        cf, pf = self._child_interframe, self._parent_interframe
        if cf._parent is not None and pf not in cf._ancestors():
            cf._reroot()
        # Already below the parent's interframe (a joint made again on the same bodies): the new
        # orientation replaces the old one, as in sympy.
        motion(cf, pf)

    @property
    def _parent_frame(self):
        return _frame_of(self._parent) or self._parent_interframe

    @property
    def _child_frame(self):
        return _frame_of(self._child) or self._child_interframe

    def _fix_points(self, offset):
        """The child's joint point at ``offset`` from the parent's, both fixed in their bodies, and the
        child's mass centre's velocity from the child's joint point."""
        self._child_point.set_pos(self._parent_point, offset)
        self._parent_point.set_vel(self._parent_frame, 0)
        self._child_point.set_vel(self._child_frame, 0)

    def _turn_about(self, axis, q, u):
        """Orients the child's interframe by ``q`` about ``axis``, with angular velocity ``u`` about it."""

        def motion(frame, parent):
            frame.orient_axis(parent, axis, q)
            frame.set_ang_vel(parent, u * axis.normalize())

        self._hang_child(motion)

    @staticmethod
    def _given_axis(axis, body, interframe):
        """The deprecated ``parent_axis``/``child_axis``: as given, or the body's frame's x."""
        if axis is None:
            return getattr(body, "frame", None).x if hasattr(body, "frame") else interframe.x
        if not isinstance(axis, Vector):
            raise TypeError("Axis must be a Vector.")
        return axis

    @property
    def parent_axis(self):
        """The axis of the parent's frame (deprecated with ``parent_axis``, as in sympy)."""
        return self._parent_axis

    @property
    def child_axis(self):
        """The axis of the child's frame (deprecated with ``child_axis``, as in sympy)."""
        return self._child_axis

    def _axis(self, axis):
        """A joint axis: given (a Vector fixed in the parent's interframe) or its x."""
        if axis is None:
            return self._parent_interframe.x
        if not isinstance(axis, Vector):
            raise TypeError(f"a joint axis is a Vector, not {type(axis).__name__}")
        try:
            turns = axis.dt(self._parent_interframe) != 0
        except ValueError:  # given in the child's frames, not yet related to the parent's
            turns = False
        if turns:
            raise ValueError(f"the joint axis {axis} turns relative to the parent's interframe")
        return axis

    # --- what a joint has ---------------------------------------------------------------------------
    def __str__(self):
        return f"{type(self).__name__}: {self._name}  parent: {self._parent}  child: {self._child}"

    __repr__ = __str__

    name = property(lambda self: self._name, doc="The joint's name.")
    parent = property(lambda self: self._parent, doc="The parent body.")
    child = property(lambda self: self._child, doc="The child body.")
    coordinates = property(lambda self: self._coordinates, doc="The joint's generalized coordinates.")
    speeds = property(lambda self: self._speeds, doc="The joint's generalized speeds.")
    kdes = property(lambda self: self._kdes, doc="``u - q' = 0``, one per coordinate (sympy's sign).")
    parent_point = property(lambda self: self._parent_point, doc="The joint's point on the parent.")
    child_point = property(lambda self: self._child_point, doc="The joint's point on the child.")
    parent_interframe = property(lambda self: self._parent_interframe, doc="The parent's joint frame.")
    child_interframe = property(lambda self: self._child_interframe, doc="The child's joint frame.")


def _check_distinct(symbols):
    seen = []
    for s in symbols:
        if s in seen:
            raise ValueError(f"{s} is given twice among the joint's coordinates and speeds")
        seen.append(s)


class PinJoint(Joint):
    """A revolute joint: the child's interframe turns by ``q`` about ``joint_axis`` (fixed in both
    interframes; default the parent interframe's x), with angular velocity ``u`` about it; the joint
    points coincide."""

    def __init__(self, name, parent, child, coordinates=None, speeds=None, parent_point=None,
                 child_point=None, parent_interframe=None, child_interframe=None, parent_axis=None,
                 child_axis=None, joint_axis=None, parent_joint_pos=None, child_joint_pos=None):
        self._joint_axis_given = joint_axis
        super().__init__(name, parent, child, coordinates, speeds, parent_point, child_point, parent_interframe,
                         child_interframe, parent_axis, child_axis, parent_joint_pos, child_joint_pos)

    joint_axis = property(lambda self: self._joint_axis, doc="The axis of rotation.")

    def _generate_coordinates(self, coordinates):
        return self._fill_coordinate_list(coordinates, 1, "q")

    def _generate_speeds(self, speeds):
        return self._fill_coordinate_list(speeds, 1, "u")

    def _orient_frames(self):
        self._joint_axis = self._axis(self._joint_axis_given)
        self._turn_about(self._joint_axis, self._coordinates[0], self._speeds[0])

    def _set_linear_velocity(self):
        self._fix_points(0)
        self._child.masscenter.v2pt_theory(self._parent_point, self._parent_frame, self._child_frame)


class PrismaticJoint(Joint):
    """A sliding joint: the child's joint point at ``q`` along ``joint_axis`` (default the parent
    interframe's x) from the parent's, moving at ``u`` along it; the interframes aligned."""

    def __init__(self, name, parent, child, coordinates=None, speeds=None, parent_point=None,
                 child_point=None, parent_interframe=None, child_interframe=None, parent_axis=None,
                 child_axis=None, joint_axis=None, parent_joint_pos=None, child_joint_pos=None):
        self._joint_axis_given = joint_axis
        super().__init__(name, parent, child, coordinates, speeds, parent_point, child_point, parent_interframe,
                         child_interframe, parent_axis, child_axis, parent_joint_pos, child_joint_pos)

    joint_axis = property(lambda self: self._joint_axis, doc="The axis of translation.")

    def _generate_coordinates(self, coordinates):
        return self._fill_coordinate_list(coordinates, 1, "q")

    def _generate_speeds(self, speeds):
        return self._fill_coordinate_list(speeds, 1, "u")

    def _orient_frames(self):
        self._joint_axis = self._axis(self._joint_axis_given)
        axis = self._joint_axis
        self._hang_child(lambda frame, parent: frame.orient_axis(parent, axis, 0))

    def _set_linear_velocity(self):
        axis = self._joint_axis.normalize()
        q, u = self._coordinates[0], self._speeds[0]
        self._fix_points(q * axis)
        self._child_point.set_vel(self._parent_frame, u * axis)
        self._child.masscenter.set_vel(self._parent_frame, u * axis)


class CylindricalJoint(Joint):
    """A joint that turns by ``q0`` about ``joint_axis`` and slides by ``q1`` along it (speeds ``u0``,
    ``u1``)."""

    def __init__(self, name, parent, child, rotation_coordinate=None, translation_coordinate=None,
                 rotation_speed=None, translation_speed=None, parent_point=None, child_point=None,
                 parent_interframe=None, child_interframe=None, joint_axis=None):
        self._joint_axis_given = joint_axis
        coordinates = (rotation_coordinate, translation_coordinate)
        speeds = (rotation_speed, translation_speed)
        super().__init__(name, parent, child, coordinates, speeds, parent_point, child_point, parent_interframe,
                         child_interframe)

    joint_axis = property(lambda self: self._joint_axis, doc="The axis of rotation and translation.")
    rotation_coordinate = property(lambda self: self._coordinates[0], doc="The angle about the axis.")
    translation_coordinate = property(lambda self: self._coordinates[1], doc="The distance along the axis.")
    rotation_speed = property(lambda self: self._speeds[0], doc="The angle's speed.")
    translation_speed = property(lambda self: self._speeds[1], doc="The distance's speed.")

    def _generate_coordinates(self, coordinates):
        return self._fill_coordinate_list(list(coordinates), 2, "q")

    def _generate_speeds(self, speeds):
        return self._fill_coordinate_list(list(speeds), 2, "u")

    def _orient_frames(self):
        self._joint_axis = self._axis(self._joint_axis_given)
        self._turn_about(self._joint_axis, self._coordinates[0], self._speeds[0])

    def _set_linear_velocity(self):
        axis = self._joint_axis.normalize()
        self._fix_points(self._coordinates[1] * axis)
        self._child_point.set_vel(self._parent_frame, self._speeds[1] * axis)
        self._child.masscenter.v2pt_theory(self._child_point, self._parent_frame, self._child_interframe)


class PlanarJoint(Joint):
    """A joint in a plane: the child turns by ``q0`` about the parent interframe's x and slides by
    ``q1``, ``q2`` along its y and z (speeds ``u0``, ``u1``, ``u2``)."""

    def __init__(self, name, parent, child, rotation_coordinate=None, planar_coordinates=None,
                 rotation_speed=None, planar_speeds=None, parent_point=None, child_point=None,
                 parent_interframe=None, child_interframe=None):
        planar_coordinates = [None, None] if planar_coordinates is None else list(planar_coordinates)
        planar_speeds = [None, None] if planar_speeds is None else list(planar_speeds)
        if len(planar_coordinates) != 2 or len(planar_speeds) != 2:
            raise ValueError("a PlanarJoint has two planar coordinates and two planar speeds")
        super().__init__(name, parent, child, [rotation_coordinate, *planar_coordinates],
                         [rotation_speed, *planar_speeds], parent_point, child_point, parent_interframe,
                         child_interframe)

    rotation_axis = property(lambda self: self._parent_interframe.x, doc="The axis of rotation.")
    planar_vectors = property(lambda self: [self._parent_interframe.y, self._parent_interframe.z],
                              doc="The directions of translation.")
    rotation_coordinate = property(lambda self: self._coordinates[0], doc="The angle.")
    planar_coordinates = property(lambda self: self._coordinates[1:, 0], doc="The distances in the plane.")
    rotation_speed = property(lambda self: self._speeds[0], doc="The angle's speed.")
    planar_speeds = property(lambda self: self._speeds[1:, 0], doc="The distances' speeds.")

    def _generate_coordinates(self, coordinates):
        return self._fill_coordinate_list(list(coordinates), 3, "q")

    def _generate_speeds(self, speeds):
        return self._fill_coordinate_list(list(speeds), 3, "u")

    def _orient_frames(self):
        self._turn_about(self._parent_interframe.x, self._coordinates[0], self._speeds[0])

    def _set_linear_velocity(self):
        pf = self._parent_interframe
        q, u = self._coordinates, self._speeds
        self._fix_points(q[1] * pf.y + q[2] * pf.z)
        self._child_point.set_vel(self._parent_frame, u[1] * pf.y + u[2] * pf.z)
        self._child.masscenter.v2pt_theory(self._child_point, self._parent_frame, self._child_frame)


class SphericalJoint(Joint):
    """A ball joint: the child's interframe oriented from the parent's by three angles (``rot_type``
    ``"BODY"`` or ``"SPACE"``, ``rot_order`` as sympy's ``orient``), its angular velocity with the
    angles' rates written as the speeds; the joint points coincide."""

    def __init__(self, name, parent, child, coordinates=None, speeds=None, parent_point=None, child_point=None,
                 parent_interframe=None, child_interframe=None, rot_type="BODY", amounts=None, rot_order=123):
        # The angles of the rotation, if not the coordinates themselves (sympy's ``amounts``).
        self._amounts = amounts
        self._rot_type = str(rot_type).upper()
        if self._rot_type not in ("BODY", "SPACE"):
            raise NotImplementedError(f"SphericalJoint(rot_type={rot_type!r}): BODY or SPACE")
        self._rot_order = rot_order
        super().__init__(name, parent, child, coordinates, speeds, parent_point, child_point, parent_interframe,
                         child_interframe)

    def _generate_coordinates(self, coordinates):
        return self._fill_coordinate_list(coordinates, 3, "q")

    def _generate_speeds(self, speeds):
        return self._fill_coordinate_list(speeds, len(self._coordinates), "u")

    def _orient_frames(self):
        q = list(self._coordinates)
        rot_type, rot_order = self._rot_type, self._rot_order
        t = dynamicsymbols._t
        to_speeds = {qi.diff(t): ui for qi, ui in zip(q, self._speeds)}

        amounts = q if self._amounts is None else list(self._amounts)

        def motion(frame, parent):
            frame.orient(parent, rot_type, amounts, rot_order)
            w = frame.ang_vel_in(parent)
            frame.set_ang_vel(parent, w.xreplace(to_speeds))

        self._hang_child(motion)

    def _set_linear_velocity(self):
        self._fix_points(0)
        self._child.masscenter.v2pt_theory(self._parent_point, self._parent_frame, self._child_frame)


class WeldJoint(Joint):
    """A rigid connection: no coordinates; the interframes aligned and the joint points coincident."""

    def __init__(self, name, parent, child, parent_point=None, child_point=None, parent_interframe=None,
                 child_interframe=None):
        super().__init__(name, parent, child, [], [], parent_point, child_point, parent_interframe,
                         child_interframe)

    def _generate_coordinates(self, coordinates):
        return sp.Matrix()

    def _generate_speeds(self, speeds):
        return sp.Matrix()

    def _orient_frames(self):
        self._hang_child(lambda frame, parent: frame.orient_axis(parent, parent.x, 0))

    def _set_linear_velocity(self):
        self._fix_points(0)
        self._child.masscenter.v2pt_theory(self._parent_point, self._parent_frame, self._child_frame)
