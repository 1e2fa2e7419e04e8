"""Musculotendon actuators along symdyn pathways: not built yet."""

from enum import IntEnum

from .._unbuilt import unbuilt_class
from ..mechanics.actuator import ForceActuator


class MusculotendonFormulation(IntEnum):
    """How a musculotendon's state is chosen (sympy's numbering)."""

    RIGID_TENDON = 0
    FIBER_LENGTH_EXPLICIT = 1
    TENDON_FORCE_EXPLICIT = 2
    FIBER_LENGTH_IMPLICIT = 3
    TENDON_FORCE_IMPLICIT = 4


_M = "symdyn.biomechanics.musculotendon"
MusculotendonBase = unbuilt_class("MusculotendonBase", _M, ForceActuator)
MusculotendonDeGroote2016 = unbuilt_class("MusculotendonDeGroote2016", _M, MusculotendonBase)
