"""Names of sympy's that symdyn has not built yet: importable where sympy has them, so that a script's
imports succeed, and raising ``NotImplementedError`` naming themselves when used."""


def unbuilt_class(name, module, base=object):
    """A class ``name`` of ``module`` that raises ``NotImplementedError`` when made."""

    def __new__(cls, *args, **kwargs):
        raise NotImplementedError(f"{module}.{name} is not supported by symdyn yet")

    return type(name, (base,), {"__new__": __new__, "__module__": module,
                                "__doc__": f"sympy's {name}: not supported by symdyn yet."})


def unbuilt_function(name, module):
    """A function ``name`` of ``module`` that raises ``NotImplementedError`` when called."""

    def fn(*args, **kwargs):
        raise NotImplementedError(f"{module}.{name} is not supported by symdyn yet")

    fn.__name__ = fn.__qualname__ = name
    fn.__module__ = module
    fn.__doc__ = f"sympy's {name}: not supported by symdyn yet."
    return fn
