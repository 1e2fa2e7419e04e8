"""sympy.physics.biomechanics's API on symdyn: ``import symdyn.biomechanics`` in place of ``import
sympy.physics.biomechanics``.

Activation dynamics (``activation``) and the characteristic curves (``curve``) are scalar expressions of
sympy's, which the layer takes in and gives out as they are: those modules are sympy's own.
Musculotendon actuators (``musculotendon``), which act along symdyn pathways, are not built yet.
"""

from .activation import ActivationBase, FirstOrderActivationDeGroote2016, ZerothOrderActivation
from .curve import (
    CharacteristicCurveCollection,
    CharacteristicCurveFunction,
    FiberForceLengthActiveDeGroote2016,
    FiberForceLengthPassiveDeGroote2016,
    FiberForceLengthPassiveInverseDeGroote2016,
    FiberForceVelocityDeGroote2016,
    FiberForceVelocityInverseDeGroote2016,
    TendonForceLengthDeGroote2016,
    TendonForceLengthInverseDeGroote2016,
)
from .musculotendon import MusculotendonBase, MusculotendonDeGroote2016, MusculotendonFormulation

__all__ = [
    "CharacteristicCurveCollection", "CharacteristicCurveFunction", "FiberForceLengthActiveDeGroote2016",
    "FiberForceLengthPassiveDeGroote2016", "FiberForceLengthPassiveInverseDeGroote2016",
    "FiberForceVelocityDeGroote2016", "FiberForceVelocityInverseDeGroote2016",
    "TendonForceLengthDeGroote2016", "TendonForceLengthInverseDeGroote2016", "ActivationBase",
    "FirstOrderActivationDeGroote2016", "ZerothOrderActivation", "MusculotendonBase",
    "MusculotendonDeGroote2016", "MusculotendonFormulation",
]
