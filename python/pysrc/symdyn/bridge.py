"""sympy expressions to symdyn expressions and back, as DAGs: each distinct subexpression crosses once,
so an expression with shared parts is never expanded into a tree (a sympy expression of 30 nested
squares, 2**30 paths, crosses as 30 nodes and comes back with its sharing).

    import sympy as sp
    from symdyn.bridge import Bridge
    b = Bridge()
    q = sp.Function("q")(sp.Symbol("t"))
    e = b.to_symdyn(sp.sin(q) ** 2 + sp.cos(q) ** 2)   # symdyn's canonical form
    back = b.to_sympy(e)                             # a sympy expression again

Symbols: a sympy ``Symbol`` is a constant, except the time symbol (``t`` unless another is given); an
applied undefined function of time ``q(t)`` (what ``dynamicsymbols`` makes) is a function of time whose
kind (``coordinate``, ``speed``, ``input`` or ``dynamic``) the bridge is told with ``declare``, else
``dynamic``; ``Derivative(q(t), (t, n))`` is its n-th derivative; ``pi`` is the constant ``π`` (exact,
bound to its value where numbers are needed). Functions: sin, cos, tan, exp, log,
Abs, sign, atan2 (``atan``, ``asin``, ``acos`` as ``atan2`` of the same value), and powers with numeric
exponents (``sqrt`` included). Anything else raises
``NotImplementedError`` naming it.
"""

import sympy as sp
from sympy.core.function import AppliedUndef

from ._symdyn import SymbolTable

_FUNCTIONS = {sp.sin: "sin", sp.cos: "cos", sp.tan: "tan", sp.exp: "exp", sp.log: "log", sp.Abs: "Abs",
              sp.sign: "sign", sp.atan2: "atan2"}
_FROM_NAME = {v: k for k, v in _FUNCTIONS.items()}
#: The name pi goes by in symdyn (a constant that is not a user's symbol).
PI = "π"


def _digits(n):
    """An integer's digits for a node: decimal while short, hexadecimal beyond (Python's ``str`` of an
    int stops at 4,300 decimal digits; ``hex`` has no limit, and symdyn reads either)."""
    return str(n) if abs(n) < 10**18 else hex(n)


def _function(name, args, evaluate):
    """sympy's function ``name`` of ``args``; ``atan2(y, 1)`` is ``atan(y)``, and the forms
    ``_inverse_trig`` writes come back as the functions they stand for: ``atan2(y, sqrt(1 - y^2))`` is
    ``asin(y)`` and ``atan2(sqrt(1 - x^2), x)`` is ``acos(x)`` (exact identities)."""
    if name == "atan2":
        y, x = args
        if x == 1:
            return sp.atan(y, evaluate=evaluate)
        if isinstance(x, sp.Pow) and x.exp == sp.S.Half and sp.expand(x.base - (1 - y**2)) == 0:
            return sp.asin(y, evaluate=evaluate)
        if isinstance(y, sp.Pow) and y.exp == sp.S.Half and sp.expand(y.base - (1 - x**2)) == 0:
            return sp.acos(x, evaluate=evaluate)
    return _FROM_NAME[name](*args, evaluate=evaluate)


def _inverse_trig(func, x, nodes):
    """``atan(x)``, ``asin(x)``, ``acos(x)`` as symdyn's ``atan2`` (exact identities, on ``[-1, 1]`` for
    the last two): ``atan2(x, 1)``, ``atan2(x, sqrt(1 - x^2))``, ``atan2(sqrt(1 - x^2), x)``. The extra
    nodes are appended to ``nodes``; the returned node is the ``atan2``."""

    def push(node):
        nodes.append(node)
        return len(nodes) - 1

    one = push(("int", "1"))
    if func is sp.atan:
        return ("fun", "atan2", [x, one])
    x2 = push(("pow", x, push(("int", "2"))))
    rest = push(("add", [one, push(("mul", [push(("int", "-1")), x2]))]))
    root = push(("pow", rest, push(("rat", "1", "2"))))
    return ("fun", "atan2", [x, root] if func is sp.asin else [root, x])


def _with_pi_evaluated(e):
    """``e`` with each function of a number (``sin(pi)``, ``cos(pi/4)``: symdyn keeps pi exact as a
    constant of its own, and a large expression is assembled without sympy's evaluation) evaluated as
    sympy would have, the expressions around them rebuilt."""
    if not isinstance(e, sp.Basic):
        return e
    fixed = {f: f.func(*f.args) for f in e.atoms(sp.Function) if f.args and all(a.is_number for a in f.args)}
    fixed = {k: v for k, v in fixed.items() if v != k}
    return e.xreplace(fixed) if fixed else e


class Bridge:
    """Converts between sympy and symdyn with one table of symbols, so that a name means the same
    symbol in every conversion."""

    #: Nodes with at most this many nodes below them are built by sympy's constructors.
    SMALL = 16

    def __init__(self, time=None):
        self.time = time if time is not None else sp.Symbol("t")
        self.table = SymbolTable()
        self.kinds = {}
        self._functions = {}
        self._symbols = {}
        self._aliases = {}  # (what, sympy object) -> its symdyn name, where another object has its own
        self._leaves = {}  # node tuple -> sympy leaf, built once

    def declare(self, functions, kind):
        """Declares sympy functions of time (``q(t)``, or their names) as ``kind``: one of
        ``coordinate``, ``speed``, ``input``, ``dynamic``."""
        if kind not in ("coordinate", "speed", "input", "dynamic"):
            raise ValueError(f"unknown kind {kind!r}")
        for f in functions:
            name = f if isinstance(f, str) else self.name_of(f)
            self.kinds[name] = kind

    def _claim(self, table, name, obj, what):
        """The symdyn name of ``obj``: its own name, unless a different sympy object of that name
        (``Symbol('x')`` and ``Symbol('x', positive=True)``, a ``Dummy('x')``, ``Function('q',
        real=True)``) already has it; then a name of its own, ``x#2``, so that the two stay two
        symbols (made one, ``x - Symbol('x', positive=True)`` was zero and the assumptions were lost).
        Converted back, each is the object it was."""
        known = table.get(name)
        if known is None:
            table[name] = obj
            return name
        if known == obj:
            return name
        alias = self._aliases.get((what, obj))
        if alias is None:
            k = 2
            while f"{name}#{k}" in table:
                k += 1
            alias = f"{name}#{k}"
            table[alias] = obj
            self._aliases[(what, obj)] = alias
            if what == "functions" and name in self.kinds:
                self.kinds.setdefault(alias, self.kinds[name])
        return alias

    def function_named(self, name):
        """The sympy function of time ``q(t)`` whose symdyn name is ``name``."""
        f = self._functions.get(name) or sp.Function(name)
        return f(self.time)

    def name_of(self, x):
        """The symdyn name of a sympy symbol, function of time ``q(t)`` or function ``q``."""
        if isinstance(x, sp.Symbol):
            return self._claim(self._symbols, x.name, x, "symbols")
        f = x.func if isinstance(x, AppliedUndef) else x
        return self._claim(self._functions, f.__name__, f, "functions")

    def _leaf(self, e):
        if e == self.time:
            return ("sym", str(e), "time")
        if isinstance(e, sp.Symbol):
            if not e.is_commutative:
                raise NotImplementedError(f"the noncommutative symbol {e} (symdyn's scalars commute)")
            if e.name in (self.time.name, PI):
                raise ValueError(
                    f"the symbol {sp.srepr(e)} is named as symdyn's {'time' if e.name == self.time.name else 'pi'}"
                    " but is not it: rename it")
            return ("sym", self._claim(self._symbols, e.name, e, "symbols"), "constant")
        if isinstance(e, AppliedUndef):
            if e.args != (self.time,):
                raise NotImplementedError(f"the function {e} (symdyn's functions are of time {self.time} alone)")
            name = self._claim(self._functions, e.func.__name__, e.func, "functions")
            return ("sym", name, self.kinds.get(name, "dynamic"))
        if isinstance(e, sp.Derivative):
            f = e.expr
            variables = e.variable_count
            if not isinstance(f, AppliedUndef) or len(variables) != 1 or variables[0][0] != self.time:
                raise NotImplementedError(f"the derivative {e} (only time derivatives of functions of time)")
            name = self._claim(self._functions, f.func.__name__, f.func, "functions")
            return ("der", name, self.kinds.get(name, "dynamic"), int(variables[0][1]))
        if isinstance(e, sp.Integer):
            return ("int", _digits(int(e)))
        if isinstance(e, sp.Rational):
            return ("rat", _digits(int(e.p)), _digits(int(e.q)))
        if isinstance(e, sp.Float):
            return ("float", float(e))
        if e is sp.pi:
            # Exact: a constant of its own (its value is bound where numbers are needed), so that
            # sin(pi/2 - q) stays exact and comes back as sympy's cos(q).
            return ("sym", PI, "constant")
        return None

    @staticmethod
    def _supported(e):
        return isinstance(e, (sp.Add, sp.Mul, sp.Pow)) or e.func in _FUNCTIONS or e.func in (sp.atan, sp.asin, sp.acos)

    def to_symdyn(self, expr):
        """A symdyn ``Expression`` from a sympy expression (or number). A function symdyn does not have
        but sympy can write out (``doit``: sympy's musculotendon curves, for one) is taken as written
        out."""
        for _ in range(8):  # each pass writes out one layer of such functions
            try:
                return self._to_symdyn(expr)
            except NotImplementedError:
                written = self._written_out(expr)
                if written is None:
                    raise
                expr = written
        return self._to_symdyn(expr)

    def _written_out(self, expr):
        """``expr`` with each function symdyn lacks replaced by what its ``doit`` gives, or ``None`` if
        that changes nothing."""
        if not isinstance(expr, sp.Basic):
            return None
        lacking = [f for f in expr.atoms(sp.Function)
                   if not isinstance(f, AppliedUndef) and not self._supported(f)]
        if not lacking:
            return None
        out = expr.xreplace({f: f.doit(deep=False) for f in lacking})
        return None if out == expr else out

    def _to_symdyn(self, expr):
        if expr is None or isinstance(expr, (str, bytes)):
            raise TypeError(f"expected a sympy expression or a number, got {type(expr).__name__}")
        expr = sp.sympify(expr)
        if not isinstance(expr, sp.Expr):
            raise NotImplementedError(
                f"{type(expr).__name__} ({expr}) has no symdyn counterpart (symdyn takes scalar expressions:"
                " convert a matrix entry by entry)")
        nodes, index = [], {}
        # Iterative post-order over distinct subexpressions (sympy objects are hashable and equal
        # when equal in structure: a repeated subexpression is visited once).
        stack = [(expr, False)]
        while stack:
            e, ready = stack.pop()
            if e in index:
                continue
            leaf = self._leaf(e)
            if leaf is not None:
                index[e] = len(nodes)
                nodes.append(leaf)
                continue
            if not ready:
                # The unsupported object itself is named, not the first argument that fails below it
                # (a Piecewise was reported as "BooleanTrue", an Integral as "Tuple").
                if not self._supported(e):
                    raise NotImplementedError(f"{type(e).__name__} ({e}) has no symdyn counterpart")
                stack.append((e, True))
                stack.extend((a, False) for a in e.args if a not in index)
                continue
            args = [index[a] for a in e.args]
            if isinstance(e, sp.Add):
                node = ("add", args)
            elif isinstance(e, sp.Mul):
                node = ("mul", args)
            elif isinstance(e, sp.Pow):
                node = ("pow", args[0], args[1])
            elif e.func in _FUNCTIONS:
                node = ("fun", _FUNCTIONS[e.func], args)
            elif e.func in (sp.atan, sp.asin, sp.acos):
                node = _inverse_trig(e.func, args[0], nodes)
            else:
                raise NotImplementedError(f"{type(e).__name__} ({e}) has no symdyn counterpart")
            index[e] = len(nodes)
            nodes.append(node)
        return self.table.build(nodes)

    def to_sympy(self, expression):
        """A sympy expression from a symdyn ``Expression``: each distinct node built once, so shared
        parts are shared objects."""
        return self.to_sympy_many([expression])[0]

    def to_sympy_many(self, expressions):
        """Several symdyn ``Expression``s as sympy expressions, built from one node list: a part shared
        between them is built once and shared.

        An expression of at most ``SMALL`` nodes (as a tree) is built by sympy's constructors, so it is
        in sympy's canonical form and compares equal to what the user writes; a larger one is assembled
        from its arguments as symdyn ordered them (``_from_args``, no re-sorting): sympy's
        canonicalization compares deep subtrees at every node, which made the conversion, not the
        derivation, the cost of a ten-link chain. Either is the same expression; ``expand``,
        ``simplify`` and the printers treat both alike."""
        from ._symdyn import nodes_of

        nodes, roots = nodes_of(list(expressions))
        built = []
        weight = []
        small = self.SMALL
        for node in nodes:
            tag = node[0]
            if tag in ("add", "mul"):
                args = [built[i] for i in node[1]]
                w = 1 + sum(weight[i] for i in node[1])
                v = sp.Add._from_args(args) if tag == "add" else sp.Mul._from_args(args)
            elif tag == "pow":
                w = 1 + weight[node[1]]
                v = sp.Pow(built[node[1]], built[node[2]], evaluate=False)
            elif tag == "fun":
                w = 1 + sum(weight[i] for i in node[2])
                v = _function(node[1], [built[i] for i in node[2]], False)
            else:
                w, v = 1, self._leaf_to_sympy(node)
            built.append(v)
            weight.append(min(w, small + 1))
        out = []
        evaluated = {}
        for r in roots:
            out.append(self._evaluated(nodes, r, evaluated) if weight[r] <= small else built[r])
        if any(node[0] == "sym" and node[1] == PI for node in nodes):
            out = [_with_pi_evaluated(e) for e in out]
        return out

    def _leaf_to_sympy(self, node):
        try:
            return self._leaves[node]
        except KeyError:
            v = self._leaves[node] = self._make_leaf(node)
            return v

    def _make_leaf(self, node):
        tag = node[0]
        if tag == "int":
            return sp.Integer(int(node[1], 0))
        if tag == "rat":
            return sp.Rational(int(node[1], 0), int(node[2], 0))
        if tag == "float":
            return sp.Float(node[1])
        if tag == "undef":
            return sp.nan
        if tag in ("sym", "der"):
            name, kind = node[1], node[2]
            if kind == "time":
                return self.time
            if kind == "constant":
                if name == PI:
                    return sp.pi
                return self._symbols.get(name) or sp.Symbol(name)
            f = self._functions.get(name) or sp.Function(name)
            v = f(self.time)
            return sp.Derivative(v, (self.time, node[3])) if tag == "der" else v
        raise ValueError(f"unknown node {tag!r}")

    def _evaluated(self, nodes, i, memo):
        """Node ``i`` built by sympy's evaluating constructors (a small tree)."""
        if i in memo:
            return memo[i]
        node = nodes[i]
        tag = node[0]
        if tag == "add":
            v = sp.Add(*[self._evaluated(nodes, j, memo) for j in node[1]])
        elif tag == "mul":
            v = sp.Mul(*[self._evaluated(nodes, j, memo) for j in node[1]])
        elif tag == "pow":
            v = sp.Pow(self._evaluated(nodes, node[1], memo), self._evaluated(nodes, node[2], memo))
        elif tag == "fun":
            v = _function(node[1], [self._evaluated(nodes, j, memo) for j in node[2]], True)
        else:
            v = self._leaf_to_sympy(node)
        memo[i] = v
        return v
