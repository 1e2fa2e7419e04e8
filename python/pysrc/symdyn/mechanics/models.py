"""sympy.physics.mechanics.models's example systems (``multi_mass_spring_damper``,
``n_link_pendulum_on_cart``): not built yet; ``symdyn.models`` has symdyn's own."""

from .._unbuilt import unbuilt_function

_M = "symdyn.mechanics.models"
multi_mass_spring_damper = unbuilt_function("multi_mass_spring_damper", _M)
n_link_pendulum_on_cart = unbuilt_function("n_link_pendulum_on_cart", _M)
