"""``JointsMethod``: sympy's deprecated equations of motion from joints (use ``System``)."""

from .._unbuilt import unbuilt_class

JointsMethod = unbuilt_class("JointsMethod", "symdyn.mechanics.jointsmethod")
