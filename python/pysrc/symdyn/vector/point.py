"""``Point``: sympy's point, a record of positions relative to other points and of velocities and
accelerations set in frames; what is not set is found the way sympy finds it (a velocity from the
nearest point along the position graph whose velocity is known)."""

import warnings

from .vector import Vector, _vec


def _expressible(v, frame):
    try:
        v.express(frame)
        return True
    except ValueError:
        return False


class Point:
    """A point (sympy's ``Point``)."""

    def __init__(self, name):
        self.name = name
        self._pos_dict = {}
        self._vel_dict = {}
        self._acc_dict = {}

    def __str__(self):
        return self.name

    __repr__ = __str__

    # --- positions -----------------------------------------------------------------------------
    def set_pos(self, otherpoint, value):
        """Sets the position of this point relative to ``otherpoint``."""
        value = _vec(value, "a position Vector")
        if not isinstance(otherpoint, Point):
            raise TypeError("A Point must be supplied")
        self._pos_dict[otherpoint] = value
        otherpoint._pos_dict[self] = -value

    def locatenew(self, name, value):
        """A new point at ``value`` from this one."""
        if not isinstance(name, str):
            raise TypeError("Must supply a valid name")
        p = Point(name)
        p.set_pos(self, _vec(value, "a position Vector"))
        return p

    def _path(self, other):
        """The shortest chain of points from this one to ``other`` along set positions."""
        if other is self:
            return [self]
        prev = {self: None}
        queue = [self]
        while queue:
            node = queue.pop(0)
            for n in node._pos_dict:
                if n not in prev:
                    prev[n] = node
                    if n is other:
                        path = [n]
                        while prev[path[-1]] is not None:
                            path.append(prev[path[-1]])
                        return path[::-1]
                    queue.append(n)
        raise ValueError(f"No Connecting Path found between {other.name} and {self.name}")

    def pos_from(self, otherpoint):
        """The position of this point relative to ``otherpoint``."""
        path = otherpoint._path(self)
        out = Vector(0)
        for a, b in zip(path, path[1:]):
            out = out + b._pos_dict[a]
        return out

    # --- velocities ----------------------------------------------------------------------------
    def set_vel(self, frame, value):
        """Sets the velocity of this point in ``frame``."""
        self._vel_dict[frame] = _vec(value, "a velocity Vector")

    def set_acc(self, frame, value):
        """Sets the acceleration of this point in ``frame``."""
        self._acc_dict[frame] = _vec(value, "an acceleration Vector")

    def vel(self, frame):
        """The velocity in ``frame``: as set, else from the nearest point along the position graph
        whose velocity in ``frame`` is known (the first such found is used, and kept, as sympy does)."""
        if frame in self._vel_dict:
            return self._vel_dict[frame]
        visited, queue, found = {self}, [self], []
        order = []
        cyclic = False
        while queue:
            node = queue.pop(0)
            for n, r in node._pos_dict.items():
                if n in visited:
                    if n is not node and n in queue:
                        cyclic = True
                    continue
                if not _expressible(r, frame):
                    continue
                visited.add(n)
                if frame in n._vel_dict:
                    found.append(n)
                    order.append(n)
                else:
                    queue.append(n)
        if not found:
            raise ValueError(f"Velocity of point {self.name} has not been defined in ReferenceFrame {frame.name}")
        best = found[0]
        if cyclic:
            warnings.warn(
                "Kinematic loops are defined among the positions of points. This is likely not desired "
                "and may cause errors in your calculations.",
                stacklevel=2,
            )
        if len(found) > 1:
            warnings.warn(
                f"Velocity of {self.name} automatically calculated based on point {best.name} but it is "
                "also possible from points(s): "
                f"{[p for p in found[1:]]}. Velocities from these points are not necessarily the same. "
                "This may cause errors in your calculations.",
                stacklevel=2,
            )
        v = best._vel_dict[frame] + self.pos_from(best).dt(frame)
        self._vel_dict[frame] = v
        return v

    def acc(self, frame):
        """The acceleration in ``frame``: as set, else the time derivative of the velocity."""
        if frame in self._acc_dict:
            return self._acc_dict[frame]
        v = self.vel(frame)
        if not v._t:
            return Vector(0)
        return v.dt(frame)

    def v2pt_theory(self, otherpoint, outframe, fixedframe):
        """The velocity from ``otherpoint``'s, both fixed in ``fixedframe``; sets and returns it."""
        w = fixedframe.ang_vel_in(outframe)
        v = otherpoint.vel(outframe) + (w ^ self.pos_from(otherpoint))
        self.set_vel(outframe, v)
        return v

    def a2pt_theory(self, otherpoint, outframe, fixedframe):
        """The acceleration from ``otherpoint``'s, both fixed in ``fixedframe``; sets and returns it."""
        w = fixedframe.ang_vel_in(outframe)
        alpha = fixedframe.ang_acc_in(outframe)
        r = self.pos_from(otherpoint)
        a = otherpoint.acc(outframe) + (alpha ^ r) + (w ^ (w ^ r))
        self.set_acc(outframe, a)
        return a

    def v1pt_theory(self, otherpoint, outframe, interframe):
        """The velocity from ``otherpoint``'s, fixed in ``interframe``, this point moving in it."""
        w = interframe.ang_vel_in(outframe)
        r = self.pos_from(otherpoint)
        v = otherpoint.vel(outframe) + self.vel(interframe) + (w ^ r)
        self.set_vel(outframe, v)
        return v

    def a1pt_theory(self, otherpoint, outframe, interframe):
        """The acceleration from ``otherpoint``'s, fixed in ``interframe``, this point moving in it."""
        w = interframe.ang_vel_in(outframe)
        alpha = interframe.ang_acc_in(outframe)
        r = self.pos_from(otherpoint)
        v = self.vel(interframe)
        a = otherpoint.acc(outframe) + self.acc(interframe) + (w ^ v) * 2 + (alpha ^ r) + (w ^ (w ^ r))
        self.set_acc(outframe, a)
        return a

    def partial_velocity(self, frame, *gen_speeds):
        """The partial velocities of this point in ``frame`` with respect to ``gen_speeds``."""
        v = self.vel(frame)
        out = tuple(v.diff(u, frame, var_in_dcm=False) for u in gen_speeds)
        return out[0] if len(out) == 1 else out
