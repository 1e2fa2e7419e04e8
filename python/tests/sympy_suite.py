"""sympy's own mechanics tests, run against ``symdyn.mechanics``.

sympy installs its test modules with the package; this loads each one from the installed sympy (nothing
of sympy's is copied into this repository), with ``sympy.physics.mechanics`` and
``sympy.physics.vector`` pointed at ``symdyn.mechanics`` while the module is imported and while its
tests run, and runs its ``test_*`` functions.

    python python/tests/sympy_suite.py          # a line per test, then the totals
    python python/tests/sympy_suite.py --more   # and sympy's kinematics, joint and System tests
"""

import contextlib
import importlib.util
import os
import sys
import time
import traceback
import types
import warnings

import sympy

import symdyn.mechanics as layer

FILES = [
    "physics/mechanics/tests/test_kane.py",
    "physics/mechanics/tests/test_kane2.py",
    "physics/mechanics/tests/test_lagrange.py",
    "physics/mechanics/tests/test_lagrange2.py",
    "physics/mechanics/tests/test_particle.py",
    "physics/mechanics/tests/test_rigidbody.py",
    "physics/vector/tests/test_point.py",
]

# Beyond the derivation tests: the kinematics, joints, System, actuators and pathways (``--more``).
MORE = [
    "physics/vector/tests/test_frame.py",
    "physics/vector/tests/test_vector.py",
    "physics/vector/tests/test_dyadic.py",
    "physics/mechanics/tests/test_joint.py",
    "physics/mechanics/tests/test_system_class.py",
    "physics/mechanics/tests/test_actuator.py",
    "physics/mechanics/tests/test_pathway.py",
]

POINTED = ("sympy.physics.mechanics", "sympy.physics.vector")


# Submodules the tests import names from directly, pointed at the layer's names.
SUBMODULES = {"sympy.physics.mechanics.body_base": ["BodyBase"]}


def _shims():
    out = {}
    for name, names in SUBMODULES.items():
        m = types.ModuleType(name)
        for n in names:
            setattr(m, n, getattr(layer, n))
        out[name] = m
    return out


@contextlib.contextmanager
def pointed_at_layer():
    """``sympy.physics.mechanics`` and ``sympy.physics.vector`` are ``symdyn.mechanics`` inside."""
    shims = _shims()
    saved_sub = {name: sys.modules.get(name) for name in shims}
    saved = {name: sys.modules.get(name) for name in POINTED}
    parents = {name: getattr(sys.modules[name.rsplit(".", 1)[0]], name.rsplit(".", 1)[1], None) for name in POINTED}
    try:
        sys.modules.update(shims)
        for name in POINTED:
            sys.modules[name] = layer
            setattr(sys.modules[name.rsplit(".", 1)[0]], name.rsplit(".", 1)[1], layer)
        yield
    finally:
        for name, m in saved_sub.items():
            if m is not None:
                sys.modules[name] = m
        for name in POINTED:
            if saved[name] is not None:
                sys.modules[name] = saved[name]
            setattr(sys.modules[name.rsplit(".", 1)[0]], name.rsplit(".", 1)[1], parents[name])


def installed(path):
    """The installed copy of one of sympy's test files."""
    return os.path.join(os.path.dirname(sympy.__file__), path)


def load(path):
    """One installed test module, imported with its mechanics imports pointed at the layer."""
    name = "symdyn_sympy_suite_" + os.path.basename(path)[:-3]
    spec = importlib.util.spec_from_file_location(name, installed(path))
    module = importlib.util.module_from_spec(spec)
    with pointed_at_layer():
        spec.loader.exec_module(module)
    return module


def collect_tests(path):
    """``[(name, function)]`` of a test file, or ``[(None, error)]`` if it does not import."""
    try:
        module = load(path)
    except Exception as e:  # an import the layer lacks: reported, not hidden
        return [(None, e)]
    return [(n, getattr(module, n)) for n in sorted(dir(module)) if n.startswith("test_")
            and callable(getattr(module, n))]


def run_one(fn):
    """``None`` when ``fn`` passes, else its error as one line."""
    with pointed_at_layer(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            fn()
        except Exception as e:
            tb = traceback.extract_tb(e.__traceback__)
            where = tb[-1] if tb else None
            at = f" (at {os.path.basename(where.filename)}:{where.lineno})" if where else ""
            return f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}{at}"[:300]
    return None


def main():
    passed = failed = 0
    files = FILES + (MORE if "--more" in sys.argv else [])
    for path in files:
        for name, fn in collect_tests(path):
            short = os.path.basename(path)
            if name is None:
                print(f"IMPORT {short}: {type(fn).__name__}: {fn}")
                failed += 1
                continue
            t0 = time.perf_counter()
            err = run_one(fn)
            dt = time.perf_counter() - t0
            if err is None:
                passed += 1
                print(f"PASS {short}::{name} ({dt:.2f} s)")
            else:
                failed += 1
                print(f"FAIL {short}::{name}: {err}")
    print(f"sympy {sympy.__version__}: {passed} passed, {failed} failed")


if __name__ == "__main__":
    main()
