"""sympy's own tests of ``sympy.physics.mechanics``, ``sympy.physics.vector`` and
``sympy.physics.biomechanics``, run against symdyn with the imports rewritten, as a user's script would be.

Each test module is read from the installed sympy (nothing of sympy's is copied into this repository)
and written twice into a scratch directory: once as it is, once with ``sympy.physics.mechanics``,
``sympy.physics.vector`` and ``sympy.physics.biomechanics`` rewritten literally to ``symdyn.mechanics``,
``symdyn.vector`` and ``symdyn.biomechanics``. Nothing else is changed and no submodule is shimmed:
what a rewritten test imports must exist in symdyn. Both copies run under the same pytest, so the
measure is what symdyn passes of what sympy itself passes there.

    python python/tests/sympy_suite.py                # a table per module, then the totals
    python python/tests/sympy_suite.py -k joint       # only modules whose path contains "joint"
    python python/tests/sympy_suite.py --failures     # and each test that sympy passes and symdyn fails
    python python/tests/sympy_suite.py --json out.json
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

PACKAGES = ("mechanics", "vector", "biomechanics")
REWRITE = re.compile(r"\bsympy\.physics\.(mechanics|vector|biomechanics)\b")


def sympy_root():
    """The installed sympy's directory (found without importing symdyn)."""
    import sympy

    return os.path.dirname(sympy.__file__)


def modules(pattern=None):
    """``[(package, file name)]`` of every installed test module of the three packages."""
    root = sympy_root()
    out = []
    for pkg in PACKAGES:
        d = os.path.join(root, "physics", pkg, "tests")
        for name in sorted(os.listdir(d)):
            if name.startswith("test_") and name.endswith(".py"):
                if pattern is None or pattern in f"{pkg}/{name}":
                    out.append((pkg, name))
    return out


def rewrite(text):
    """A test module's text with its sympy.physics imports pointed at symdyn."""
    return REWRITE.sub(lambda m: f"symdyn.{m.group(1)}", text)


def write_side(base, side, mods):
    """The test modules of one side (``sympy`` as installed, ``symdyn`` rewritten) under ``base``."""
    root = sympy_root()
    for pkg, name in mods:
        d = os.path.join(base, f"side_{side}", pkg)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(root, "physics", pkg, "tests", name), encoding="utf-8") as f:
            text = f.read()
        with open(os.path.join(d, name), "w", encoding="utf-8") as f:
            f.write(rewrite(text) if side == "symdyn" else text)


def run_side(base, side):
    """``{test id: outcome}`` for one side, outcome one of passed, failed, skipped; and failures' texts."""
    xml = os.path.join(base, f"{side}.xml")
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--import-mode=importlib",
           "--continue-on-collection-errors",
           "--rootdir", os.path.join(base, f"side_{side}"), f"--junitxml={xml}", "-o", "junit_family=xunit1",
           os.path.join(base, f"side_{side}")]
    # One hash seed: sympy orders some results by hash, and a run must count the same every time.
    env = dict(os.environ, PYTHONHASHSEED="0")
    subprocess.run(cmd, cwd=base, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False, env=env)
    outcomes, texts = {}, {}
    if not os.path.exists(xml):
        return outcomes, texts
    for case in ET.parse(xml).getroot().iter("testcase"):
        file = case.get("file") or case.get("classname", "").replace(".", "/") + ".py"
        pkg_file = "/".join(file.replace("\\", "/").split("/")[-2:])
        cls = case.get("classname", "").rsplit(".", 1)[-1]
        name = case.get("name")
        tid = f"{pkg_file}::{cls + '::' if cls.startswith('Test') else ''}{name}"
        kind = "passed"
        for child in case:
            if child.tag in ("failure", "error"):
                kind = "failed"
                texts[tid] = (child.get("message") or "").splitlines()[0][:240] if child.get("message") else ""
            elif child.tag == "skipped":
                kind = "skipped"
        if kind == "failed" or tid not in outcomes:
            outcomes[tid] = kind
    return outcomes, texts


def module_of(tid):
    return tid.split("::", 1)[0]


def measure(mods):
    """Runs both sides; ``{module: (sympy passed, symdyn passed of those, symdyn failures)}`` and the
    failure texts."""
    with tempfile.TemporaryDirectory(prefix="symdyn-sympy-suite-") as base:
        for side in ("sympy", "symdyn"):
            write_side(base, side, mods)
        ref, _ = run_side(base, "sympy")
        got, texts = run_side(base, "symdyn")
    table = {}
    for pkg, name in mods:
        table[f"{pkg}/{name}"] = [0, 0, []]
    for tid, kind in ref.items():
        if kind != "passed":
            continue
        row = table.setdefault(module_of(tid), [0, 0, []])
        row[0] += 1
        if got.get(tid) == "passed":
            row[1] += 1
        else:
            row[2].append((tid, texts.get(tid, "not collected (the module does not import)")))
    return table


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("-k", dest="pattern")
    ap.add_argument("--failures", action="store_true")
    ap.add_argument("--json")
    args = ap.parse_args()
    table = measure(modules(args.pattern))
    total_ref = total_got = 0
    print(f"{'module':48} {'sympy':>6} {'symdyn':>6} {'share':>6}")
    for mod, (ref, got, fails) in sorted(table.items()):
        total_ref += ref
        total_got += got
        share = f"{100 * got / ref:5.1f}%" if ref else "    -"
        print(f"{mod:48} {ref:6d} {got:6d} {share:>6}")
        if args.failures:
            for tid, text in fails:
                print(f"    FAIL {tid}: {text}")
    share = 100 * total_got / total_ref if total_ref else 0.0
    print(f"sympy_suite modules={len(table)} sympy_passed={total_ref} symdyn_passed={total_got} share={share:.1f}%")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({m: {"sympy": r, "symdyn": g, "failures": [t for t, _ in fl]}
                       for m, (r, g, fl) in table.items()}, f, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
