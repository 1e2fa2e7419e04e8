"""Musculotendon actuators: sympy's own models (their state, inputs, constants and the scalar equations
of their fibres and tendons), acting through symdyn pathways. sympy's ``ForceActuator`` is a force
actuator to ``symdyn.mechanics`` (a virtual subclass of its own), and a symdyn pathway is one of
sympy's pathways, so their loads are symdyn's loads."""

from sympy.physics.biomechanics.musculotendon import (  # noqa: F401
    MusculotendonBase,
    MusculotendonDeGroote2016,
    MusculotendonFormulation,
)

__all__ = ["MusculotendonBase", "MusculotendonDeGroote2016", "MusculotendonFormulation"]
