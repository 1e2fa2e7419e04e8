"""Printing of vectors, dyadics and functions of time: sympy.physics.vector's own printers and
functions (``vprint``, ``vlatex``, ``vpprint``, ``vsprint``, ``vsstrrepr``, ``init_vprinting`` and the
dot notation for time derivatives), not a second implementation. symdyn's vectors and dyadics print
through them by handing the printer the same vector on sympy frames named like theirs."""

from sympy.physics.vector.printing import (  # noqa: F401
    VectorLatexPrinter,
    VectorPrettyPrinter,
    VectorStrPrinter,
    init_vprinting,
    vlatex,
    vpprint,
    vprint,
    vsprint,
    vsstrrepr,
)

__all__ = ["VectorLatexPrinter", "VectorPrettyPrinter", "VectorStrPrinter", "init_vprinting", "vlatex",
           "vpprint", "vprint", "vsprint", "vsstrrepr"]
