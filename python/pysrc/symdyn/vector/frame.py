"""``ReferenceFrame``: sympy's mutable frame, kept as a record of what the user said (its parent, how it
is oriented, any angular velocity or acceleration set), built into symdyn's immutable frames when a
question needs them, and rebuilt when the record changes.
"""

import sympy as sp
from sympy.physics.vector import ReferenceFrame as SpFrame

from .. import _core, _symdyn
from .._core import sd, sym
from .vector import Vector, _from_terms, _unit, _vec


class ReferenceFrame:
    """A reference frame with unit vectors ``x``, ``y``, ``z`` (sympy's ``ReferenceFrame``)."""

    def __init__(self, name, indices=None, latexs=None, variables=None):
        if not isinstance(name, str):
            raise TypeError("Need to supply a valid name")
        indices = _three_names(indices, "indices")
        latexs = _three_names(latexs, "latex vector names")
        variables = _three_names(variables, "variable names")
        self.name = name
        self._indices_given = indices
        self._latexs_given = latexs
        self.indices = indices if indices is not None else ["x", "y", "z"]
        if latexs is not None:
            self.latex_vecs = latexs
        elif indices is not None:
            self.latex_vecs = [r"\mathbf{\hat{%s}_{%s}}" % (name.lower(), i) for i in indices]
        else:
            self.latex_vecs = [r"\mathbf{\hat{%s}_%s}" % (name.lower(), i) for i in self.indices]
        names = variables if variables is not None else [f"{name}_{i}" for i in ("x", "y", "z")]
        self.varlist = tuple(CoordinateSym(n, self, k) for k, n in enumerate(names))
        self._parent = None
        self._orientation = None  # (kind, args)
        self._w_link = None  # measure numbers of the angular velocity in the parent, given (a Vector)
        self._w_loose = {}  # angular velocities set relative to frames that are not related
        self._alpha = {}  # angular accelerations set by the user
        self._children = []
        self._built = {}  # realm (None: the layer's own) -> (parent's symdyn frame, this frame's)
        self._shadow_frame = None
        self.x = self._unit(0)
        self.y = self._unit(1)
        self.z = self._unit(2)

    def _unit(self, i):
        v = Vector(0)
        v._t = {self: _unit(i)}
        return v

    def __str__(self):
        return self.name

    __repr__ = __str__

    def __iter__(self):
        return iter([self.x, self.y, self.z])

    def __getitem__(self, ind):
        """A unit vector by its index name (``N["x"]``), or a coordinate variable by number (``N[0]``)."""
        if isinstance(ind, str):
            if ind in self.indices:
                return (self.x, self.y, self.z)[self.indices.index(ind)]
            raise ValueError("Not a defined index")
        if ind not in (0, 1, 2):
            raise ValueError(f"a frame's coordinate variables are numbered 0, 1 and 2, not {ind!r}")
        return self.varlist[ind]

    # The unit dyads (``N.xy = N.x | N.y``) and the unit dyadic ``N.u``.
    xx = property(lambda self: self.x.outer(self.x), doc="``x | x``.")
    xy = property(lambda self: self.x.outer(self.y), doc="``x | y``.")
    xz = property(lambda self: self.x.outer(self.z), doc="``x | z``.")
    yx = property(lambda self: self.y.outer(self.x), doc="``y | x``.")
    yy = property(lambda self: self.y.outer(self.y), doc="``y | y``.")
    yz = property(lambda self: self.y.outer(self.z), doc="``y | z``.")
    zx = property(lambda self: self.z.outer(self.x), doc="``z | x``.")
    zy = property(lambda self: self.z.outer(self.y), doc="``z | y``.")
    zz = property(lambda self: self.z.outer(self.z), doc="``z | z``.")
    u = property(lambda self: self.xx + self.yy + self.zz, doc="The unit dyadic ``xx + yy + zz``.")

    def variable_map(self, otherframe):
        """This frame's coordinate variables in terms of ``otherframe``'s (the origins taken as one):
        ``{self[i]: sum_j dcm[i, j] * otherframe[j]}``."""
        m = self.dcm(otherframe)
        return {self.varlist[i]: sp.Add(*[m[i, j] * otherframe.varlist[j] for j in range(3)]) for i in range(3)}

    def _shadow(self):
        if self._shadow_frame is None:
            self._shadow_frame = SpFrame(self.name, indices=self._indices_given, latexs=self._latexs_given)
        return self._shadow_frame

    # --- building symdyn frames ----------------------------------------------------------------
    def _rust(self, realm=None):
        """This frame as symdyn's (in ``realm``: with its kinds), built from the record."""
        built = self._built.get(realm)
        if self._parent is None:
            if built is None:
                rf = _symdyn.Frame.root(self.name)
                _core.register(self, rf)
                built = (None, rf)
                self._built[realm] = built
            return built[1]
        prf = self._parent._rust(realm)
        if built is not None and built[0] is prf:
            return built[1]
        try:
            rf = self._build(prf, realm)
        except _symdyn.SymdynError as e:  # not a rotation, a zero quaternion, an axis not fixed
            raise ValueError(str(e)) from None
        self._built[realm] = (prf, rf)
        return rf

    def _build(self, prf, realm):
        ex = (lambda e: e) if realm is None else realm.ex
        kind, args = self._orientation

        def make(w=None):
            if kind == "axis":
                axis, angle = args
                terms = axis._terms() if realm is None else realm.terms(axis)
                return prf.orient_axis(self.name, terms, ex(angle), w)
            if kind in ("body", "space"):
                angles, seq = args
                return prf.orient_angles(self.name, seq, [ex(a) for a in angles], kind == "space", w)
            if kind == "quaternion":
                return prf.orient_quaternion(self.name, [ex(a) for a in args], w)
            if kind == "dcm":
                return prf.orient_dcm(self.name, [ex(a) for a in args], w)
            raise AssertionError(kind)

        rf = make()
        _core.register(self, rf)
        if self._w_link is not None:
            # The given angular velocity as measure numbers in this frame (terms in this very frame
            # map to the frame just made, whose orientation is the same).
            if realm is None:
                terms = [(rf if f is self else f._rust(), *c) for f, c in self._w_link._t.items()]
            else:
                terms = [(rf if f is self else realm.frame(f), *realm.many(c)) for f, c in self._w_link._t.items()]
            w = list(_symdyn.vec_components(terms, rf)) if terms else [_core.ZERO] * 3
            rf = make(w)
            _core.register(self, rf)
        return rf

    def _invalidate(self):
        self._built = {}
        for c in self._children:
            c._invalidate()

    def _ancestors(self):
        out, f = [], self._parent
        while f is not None:
            out.append(f)
            f = f._parent
        return out

    def _dict_list(self, other, num):
        """The frames from this one to ``other`` along their relations, both ends included (sympy's
        ``_dict_list``; ``num`` names its graph, 0 orientation, 1 angular velocity, 2 angular
        acceleration, which are one tree in symdyn). No path is a ``ValueError``."""
        if num not in (0, 1, 2):
            raise ValueError("Valid values for num are 0, 1, or 2.")
        up = [self] + self._ancestors()
        theirs = [other] + other._ancestors()
        common = next((f for f in up if f in theirs), None)
        if common is None:
            raise ValueError(f"No connecting path found between {self} and {other}.")
        down = theirs[:theirs.index(common)]
        return up[:up.index(common) + 1] + list(reversed(down))

    # --- orientation ---------------------------------------------------------------------------
    def _set_orientation(self, parent, kind, args):
        if not isinstance(parent, ReferenceFrame):
            raise TypeError(f"{parent!r} is not a ReferenceFrame")
        if parent is self or self in parent._ancestors():
            raise NotImplementedError(
                f"orienting {self.name} relative to {parent.name}, which is oriented relative to {self.name} "
                "(symdyn's frames form a tree: orient the child relative to the parent)"
            )
        if self._parent is not None and self in self._parent._children:
            self._parent._children.remove(self)
        self._parent = parent
        parent._children.append(self)
        self._orientation = (kind, args)
        self._w_link = None
        self._w_loose = {}
        self._alpha = {}
        self._invalidate()

    def _reroot(self):
        """Makes this frame the root of its tree of frames, every relation kept: each orientation on
        the way up is turned round (an axis rotation by the opposite angle, any other by its
        transposed direction cosines), and so is an angular velocity given on it. A joint uses it to
        orient a child's interframe that the user fixed in the child's frame."""
        path = []
        f = self
        while f._parent is not None:
            path.append(f)
            f = f._parent
        for child in reversed(path):  # from the top: each parent is a root when it is turned
            parent = child._parent
            kind, args = child._orientation
            w = child._w_link
            if kind == "axis":
                axis, angle = args
                # The axis is fixed in both frames, with the same measure numbers in each: written on
                # the frame that becomes the parent (its measure numbers in the old one).
                m = axis.to_matrix(parent)
                inverse = ("axis", (m[0] * child.x + m[1] * child.y + m[2] * child.z, -angle))
            else:
                m = child.dcm(parent)  # child.dcm(parent): the parent's is its transpose
                inverse = ("dcm", tuple(sd(x) for x in m.T))
            child._parent = None
            parent_children = parent._children
            if child in parent_children:
                parent_children.remove(child)
            child._orientation = None
            child._w_link = None
            parent._parent = child
            child._children.append(parent)
            parent._orientation = inverse
            parent._w_link = -w if w is not None else None
            child._invalidate()
        self._invalidate()

    def orient_axis(self, parent, axis, angle):
        """Rotation by ``angle`` about ``axis`` (a vector fixed in both frames)."""
        if not isinstance(axis, Vector) and isinstance(angle, Vector):
            axis, angle = angle, axis
        if not isinstance(axis, Vector):
            raise TypeError("the axis must be a Vector")
        self._set_orientation(parent, "axis", (axis, sd(angle)))

    def orient_explicit(self, parent, dcm):
        """Orientation by ``dcm``, the matrix sympy takes here (``parent.dcm(self)``)."""
        m = sp.Matrix(dcm)
        if m.shape != (3, 3):
            raise ValueError("the direction cosine matrix must be 3x3")
        self._set_orientation(parent, "dcm", tuple(sd(x) for x in m.T))

    def orient_dcm(self, parent, dcm):
        """Orientation by ``dcm = self.dcm(parent)``."""
        m = sp.Matrix(dcm)
        self._set_orientation(parent, "dcm", tuple(sd(x) for x in m))

    def orient_body_fixed(self, parent, angles, rotation_order):
        """Three successive rotations about this frame's axes (``'123'``, ``'zxz'``, ...)."""
        self._set_orientation(parent, "body", (_three_angles(angles), _sequence(rotation_order)))

    def orient_space_fixed(self, parent, angles, rotation_order):
        """Three successive rotations about the parent's axes."""
        self._set_orientation(parent, "space", (_three_angles(angles), _sequence(rotation_order)))

    def orient_quaternion(self, parent, numbers):
        """Orientation by Euler parameters ``(q0, q1, q2, q3)``, scalar first."""
        if not isinstance(numbers, (list, tuple, sp.MatrixBase)) or len(numbers) != 4:
            raise TypeError("Amounts are a list or tuple of length 4")
        self._set_orientation(parent, "quaternion", tuple(sd(a) for a in numbers))

    def orient(self, parent, rot_type, amounts, rot_order=""):
        """sympy's ``orient``: ``'Axis'``, ``'Body'``, ``'Space'``, ``'Quaternion'`` or ``'DCM'``."""
        t = rot_type.upper()
        if t in ("AXIS", "QUATERNION", "DCM") and rot_order not in ("", None):
            raise TypeError(f"{rot_type} orientation takes no rotation order")
        if t == "AXIS":
            if not isinstance(amounts, (list, tuple)):
                raise TypeError("Amounts are a list or tuple of length 2")
            self.orient_axis(parent, amounts[1], amounts[0])
        elif t == "DCM":
            self.orient_explicit(parent, amounts)
        elif t == "BODY":
            self.orient_body_fixed(parent, amounts, rot_order)
        elif t == "SPACE":
            self.orient_space_fixed(parent, amounts, rot_order)
        elif t == "QUATERNION":
            self.orient_quaternion(parent, amounts)
        else:
            raise NotImplementedError(f"That is not an implemented rotation: {rot_type}")

    def orientnew(self, newname, rot_type, amounts, rot_order="", variables=None, indices=None, latexs=None):
        """A new frame (of this frame's class) oriented relative to this one."""
        f = self.__class__(newname, indices=indices, latexs=latexs, variables=variables)
        f.orient(self, rot_type, amounts, rot_order)
        return f

    # --- questions -----------------------------------------------------------------------------
    def dcm(self, otherframe):
        """``^self C ^other`` as a sympy Matrix (row ``i``: this frame's ``i``-th unit vector in the
        other's), as sympy's ``dcm``."""
        m = self._rust().dcm(otherframe._rust())
        return sp.Matrix(3, 3, [sym(e) for e in m])

    def ang_vel_in(self, otherframe):
        """The angular velocity of this frame in ``otherframe``."""
        if otherframe in self._w_loose:
            return self._w_loose[otherframe]
        if self in otherframe._w_loose:
            return -otherframe._w_loose[self]
        try:
            return _from_terms(self._rust().ang_vel_in(otherframe._rust()))
        except _symdyn.SymdynError as e:
            raise ValueError(str(e)) from None

    def ang_acc_in(self, otherframe):
        """The angular acceleration of this frame in ``otherframe``."""
        if otherframe in self._alpha:
            return self._alpha[otherframe]
        if self in otherframe._alpha:
            return -otherframe._alpha[self]
        if otherframe in self._w_loose or self in otherframe._w_loose:
            return self.ang_vel_in(otherframe).dt(otherframe)
        try:
            return _from_terms(self._rust().ang_acc_in(otherframe._rust()))
        except _symdyn.SymdynError as e:
            raise ValueError(str(e)) from None

    def set_ang_vel(self, otherframe, value):
        """Sets the angular velocity of this frame in ``otherframe``."""
        value = value if isinstance(value, Vector) else _vec(value, "a Vector")
        if not isinstance(value, Vector):
            raise TypeError("the angular velocity must be a Vector")
        if otherframe is self._parent:
            self._w_link = value
            self._invalidate()
        elif self is otherframe._parent:
            otherframe._w_link = -value
            otherframe._invalidate()
        elif self._parent is not None and otherframe in self._ancestors():
            self._w_link = value - self._parent.ang_vel_in(otherframe)
            self._invalidate()
        else:
            self._w_loose[otherframe] = value
            otherframe._w_loose.pop(self, None)

    def set_ang_acc(self, otherframe, value):
        """Sets the angular acceleration of this frame in ``otherframe``."""
        value = value if isinstance(value, Vector) else _vec(value, "a Vector")
        if not isinstance(value, Vector):
            raise TypeError("the angular acceleration must be a Vector")
        self._alpha[otherframe] = value
        otherframe._alpha.pop(self, None)

    def partial_velocity(self, frame, *gen_speeds):
        """The partial angular velocities of this frame in ``frame`` with respect to ``gen_speeds``."""
        w = self.ang_vel_in(frame)
        out = tuple(w.diff(u, frame, var_in_dcm=False) for u in gen_speeds)
        return out[0] if len(out) == 1 else out


def _three_names(names, what):
    """Three strings (a frame's indices, latex names or variable names), or ``None``: anything but a
    list or tuple of strings is a ``TypeError``, another count a ``ValueError``, as in sympy."""
    if names is None:
        return None
    if not isinstance(names, (list, tuple)):
        raise TypeError(f"Supply the {what} as a list")
    if len(names) != 3:
        raise ValueError(f"Supply 3 {what}")
    if not all(isinstance(n, str) for n in names):
        raise TypeError(f"The {what} must be strings")
    return list(names)


def _sequence(order):
    """A rotation order as digits (``'xyz'`` is ``'123'``): one of the twelve sequences that never turn
    about one axis twice in a row (``'222'`` is a ``TypeError``)."""
    s = str(order).upper().replace("X", "1").replace("Y", "2").replace("Z", "3")
    if len(s) != 3 or any(c not in "123" for c in s) or s[0] == s[1] or s[1] == s[2]:
        raise TypeError(f"the rotation order {order!r} is not valid")
    return s


def _three_angles(angles):
    if not isinstance(angles, (list, tuple, sp.MatrixBase)) or len(angles) != 3:
        raise TypeError("Amounts are a list or tuple of length 3")
    return tuple(sd(a) for a in angles)




class CoordinateSym(sp.Symbol):
    """A coordinate variable of a frame (``N[0]``, named ``N_x``): a sympy symbol that knows its frame
    and index, equal to another only if both are."""

    def __new__(cls, name, frame, index):
        if not isinstance(frame, ReferenceFrame):
            raise TypeError(f"a coordinate variable belongs to a ReferenceFrame, not {type(frame).__name__}")
        if index not in (0, 1, 2):
            raise ValueError(f"a coordinate variable's index is 0, 1 or 2, not {index}")
        obj = sp.Symbol.__xnew__(cls, name)
        obj._id = (frame, index)
        return obj

    def __getnewargs_ex__(self):
        return (self.name, *self._id), {}

    @property
    def frame(self):
        """The frame the variable belongs to."""
        return self._id[0]

    def __eq__(self, other):
        if isinstance(other, CoordinateSym):
            return other._id == self._id
        return False

    def __ne__(self, other):
        return not self == other

    def __hash__(self):
        return hash((id(self._id[0]), self._id[1]))

    def _hashable_content(self):
        return (self.name, id(self._id[0]), self._id[1])


def _check_frame(other):
    """Raises ``VectorTypeError`` if ``other`` is not a ReferenceFrame."""
    from .vector import VectorTypeError

    if not isinstance(other, ReferenceFrame):
        raise VectorTypeError(other, ReferenceFrame("A"))
