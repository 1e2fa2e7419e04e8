"""symdyn: symbolic multibody dynamics (Kane's and Lagrange's methods) compiled to fast numeric code.

    import symdyn
    cp = symdyn.compile(symdyn.models.cart_pole())
    dx = cp.rhs(0.0, [0.0, 0.1, 0.0, 0.0])          # x' = [q'; u'] as a numpy array
    t, x, names = cp.simulate([0.0, 0.1, 0.0, 0.0], 10.0)
    A, B = cp.linearize([0.0, 0.0, 0.0, 0.0])

Errors are ``symdyn.SymdynError`` and its subclasses, with the Rust error's message and its ``kind``.
"""

from . import models
from .animation import Animation, animate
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
    lqr,
)
from ._symdyn import compile as _compile


def compile(model, method="kane", parameters=None):
    """A compiled state derivative of ``model``: one of ``symdyn.models``, a
    ``symdyn.mechanics.KanesMethod`` after ``kanes_equations`` or a ``System`` after ``form_eoms``
    (the state ``[q; u]`` in the
    method's order, the functions of time it did not name as coordinates or speeds its inputs, in
    name order). ``parameters`` gives every constant's value, as ``{sympy Symbol or name: value}``
    (required for a ``KanesMethod``; for a built-in model they replace its defaults)."""
    from .mechanics.kane import KanesMethod
    from .mechanics.system import System

    if isinstance(model, System):
        if not isinstance(model.eom_method, KanesMethod):
            raise ValueError("compile a System after form_eoms() with KanesMethod")
        model = model.eom_method
    if isinstance(model, KanesMethod):
        if method != "kane":
            raise ValueError("a KanesMethod compiles by Kane's method")
        import sympy as sp

        values = {}
        for k, v in (parameters or {}).items():
            values[sp.Symbol(k) if isinstance(k, str) else k] = v
        sd_model = model._compile_model(values)
        out = _compile(sd_model, "kane")
        return out
    out = _compile(model, method)
    if parameters:
        out.set_parameters({str(k): v for k, v in parameters.items()})
    return out


__all__ = [
    "Animation",
    "animate",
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
