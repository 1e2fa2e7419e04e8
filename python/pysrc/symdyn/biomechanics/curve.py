"""Musculotendon characteristic curves: sympy's own (scalar functions, which the layer takes as they
are)."""

from sympy.physics.biomechanics.curve import (  # noqa: F401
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

__all__ = [
    "CharacteristicCurveCollection", "CharacteristicCurveFunction", "FiberForceLengthActiveDeGroote2016",
    "FiberForceLengthPassiveDeGroote2016", "FiberForceLengthPassiveInverseDeGroote2016",
    "FiberForceVelocityDeGroote2016", "FiberForceVelocityInverseDeGroote2016",
    "TendonForceLengthDeGroote2016", "TendonForceLengthInverseDeGroote2016",
]
