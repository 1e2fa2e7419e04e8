"""Field functions of sympy.physics.vector (``curl``, ``divergence``, ``gradient``, ``is_conservative``,
``is_solenoidal``, ``scalar_potential``, ``scalar_potential_difference``): they need a frame's
coordinate variables, which symdyn's frames do not have yet."""

from .._unbuilt import unbuilt_function

_M = "symdyn.vector.fieldfunctions"
curl = unbuilt_function("curl", _M)
divergence = unbuilt_function("divergence", _M)
gradient = unbuilt_function("gradient", _M)
is_conservative = unbuilt_function("is_conservative", _M)
is_solenoidal = unbuilt_function("is_solenoidal", _M)
scalar_potential = unbuilt_function("scalar_potential", _M)
scalar_potential_difference = unbuilt_function("scalar_potential_difference", _M)

__all__ = ["curl", "divergence", "gradient", "is_conservative", "is_solenoidal", "scalar_potential",
           "scalar_potential_difference"]
