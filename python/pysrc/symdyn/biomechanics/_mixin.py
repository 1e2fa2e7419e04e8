"""The naming mixin of sympy's biomechanics classes: sympy's own."""

from sympy.physics.biomechanics._mixin import _NamedMixin  # noqa: F401
