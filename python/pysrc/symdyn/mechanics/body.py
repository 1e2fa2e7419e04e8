"""``Body``: sympy's deprecated union of a particle and a rigid body (use ``Particle`` or ``RigidBody``)."""

from .._unbuilt import unbuilt_class

Body = unbuilt_class("Body", "symdyn.mechanics.body")
