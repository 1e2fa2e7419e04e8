"""symdyn: symbolic multibody dynamics (Kane's and Lagrange's methods) compiled to fast numeric code.

    import symdyn
    cp = symdyn.compile(symdyn.models.cart_pole())
    dx = cp.rhs(0.0, [0.0, 0.1, 0.0, 0.0])          # x' = [q'; u'] as a numpy array
    t, x, names = cp.simulate([0.0, 0.1, 0.0, 0.0], 10.0)
    A, B = cp.linearize([0.0, 0.0, 0.0, 0.0])

Errors are ``symdyn.SymdynError`` and its subclasses, with the Rust error's message and its ``kind``.
"""

from . import models
from ._symdyn import (
    ConvergenceError,
    LengthError,
    NonFiniteError,
    ParameterError,
    SimulationError,
    SingularError,
    StateDerivative,
    SymdynError,
    __version__,
    compile,
    lqr,
)

__all__ = [
    "ConvergenceError",
    "LengthError",
    "NonFiniteError",
    "ParameterError",
    "SimulationError",
    "SingularError",
    "StateDerivative",
    "SymdynError",
    "__version__",
    "compile",
    "lqr",
    "models",
]
