#!/usr/bin/env python3
"""Fails when a folder on a decision path calls one of libm's inexact functions.

Usage: check_portable_math.py SOURCE_ROOT FOLDER...
       check_portable_math.py --self-test

glibc picks different code for exp, log, pow, sin and the rest per CPU, so the simulator and
the strategies use their own (sim/trig.h, numeric/portable_math.h; docs/design.md,
"Determinism"). A call is `std::NAME(`, `::NAME(` or an unqualified `NAME(` of a libm function
other than the ones IEEE 754 makes exact (sqrt, floor, ceil, round, nearbyint, fabs, frexp,
ldexp, fmod, ...); `numeric::NAME(`, a member `.NAME(`, the definition `double NAME(` and an
unqualified call of a function the same file defines (sim/trig.cpp's atan calls its own) are
not. Comments and string literals are skipped. Every call is printed as file:line.
"""
import os
import re
import sys
import tempfile

INEXACT = ("exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "pow", "cbrt", "hypot",
           "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh",
           "acosh", "atanh", "erf", "erfc", "lgamma", "tgamma", "sincos")
NAMES = "|".join(sorted(INEXACT, key=len, reverse=True))
# std::NAME( or ::NAME( or NAME( not preceded by a letter, digit, '_', '.', ':' or '>'.
CALL = re.compile(r"(?:\bstd::|(?<![\w.:>])::|(?<![\w.:>]))(%s)[fl]?\s*\(" % NAMES)
DEFINITION = re.compile(r"\b(?:double|float|void)\s+$")
COMMENT_OR_STRING = re.compile(r'//[^\n]*|/\*.*?\*/|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'', re.S)


def blank(match):
    # Keep the line breaks so that line numbers stay right.
    return re.sub(r"[^\n]", " ", match.group(0))


def calls(text):
    code = COMMENT_OR_STRING.sub(blank, text)
    found, own = [], set()
    for m in CALL.finditer(code):
        start = code.rfind("\n", 0, m.start()) + 1
        if DEFINITION.search(code[start:m.start()]):
            own.add(m.group(0).rstrip("( "))
            continue
        found.append((code.count("\n", 0, m.start()) + 1, m.group(0).rstrip("( ")))
    return [(line, call) for line, call in found if call not in own]


def check(root, folders):
    found = []
    for folder in folders:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, folder)):
            dirnames.sort()
            for name in sorted(filenames):
                if not name.endswith((".h", ".cpp")):
                    continue
                path = os.path.join(dirpath, name)
                with open(path, encoding="utf-8", errors="replace") as f:
                    for line, call in calls(f.read()):
                        found.append("%s:%d: calls libm's %s (use numeric/portable_math.h or "
                                     "sim/trig.h; docs/design.md, Determinism)"
                                     % (os.path.relpath(path, root), line, call))
    return found


def self_test():
    refused = {
        "a.cpp": "double f(double x) { return std::exp(x); }\n",
        "b.cpp": "#include <cmath>\ndouble f(double x) {\n  return ::lgamma(x);\n}\n",
        "c.cpp": "double f(double x) { return log(x) + powf(x, 2); }\n",
        "d.cpp": "double atan(double x) { return x; }\ndouble g(double x) { return std::atan(x); }\n",
    }
    allowed = ("// std::exp(x) in a comment, \"std::log(\" in a string\n"
               "double exp(double x);\n"
               "double g(double x) { return numeric::exp(x) + std::sqrt(x) + std::floor(x); }\n"
               "double h(Rng& r) { return r.log(1.0) + std::fabs(std::nearbyint(2.5)); }\n"
               "void sincos(double x, double& s, double& c);\n"
               "double sin(double x) { double s, c; sincos(x, s, c); return s; }\n")
    failures = 0
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "f"))
        for name, text in dict(refused, **{"ok.cpp": allowed}).items():
            with open(os.path.join(root, "f", name), "w") as f:
                f.write(text)
        report = check(root, ["f"])
        expected = ["f/a.cpp:1: calls libm's std::exp", "f/b.cpp:3: calls libm's ::lgamma",
                    "f/c.cpp:1: calls libm's log", "f/c.cpp:1: calls libm's powf",
                    "f/d.cpp:2: calls libm's std::atan"]
        for e in expected:
            if not any(r.startswith(e) for r in report):
                print("not reported: %s\ngot:\n%s" % (e, "\n".join(report)))
                failures += 1
        if any(r.startswith("f/ok.cpp") for r in report):
            print("reported what is allowed:\n" + "\n".join(report))
            failures += 1
        if len(report) != len(expected):
            print("expected %d reports, got:\n%s" % (len(expected), "\n".join(report)))
            failures += 1
    print("%d case(s) failed" % failures if failures else "every libm call was reported")
    return 1 if failures else 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root, folders = sys.argv[1], sys.argv[2:]
    found = check(root, folders)
    for line in found:
        print(line)
    if found:
        print("%d libm call(s) on a decision path" % len(found))
        return 1
    print("no libm call in %s" % ", ".join(folders))
    return 0


if __name__ == "__main__":
    sys.exit(main())
