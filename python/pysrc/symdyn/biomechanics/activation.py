"""Activation dynamics: sympy's own (scalar expressions and matrices of them, which the layer takes as
they are)."""

from sympy.physics.biomechanics.activation import (  # noqa: F401
    ActivationBase,
    FirstOrderActivationDeGroote2016,
    ZerothOrderActivation,
)

__all__ = ["ActivationBase", "FirstOrderActivationDeGroote2016", "ZerothOrderActivation"]
