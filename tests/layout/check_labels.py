#!/usr/bin/env python3
"""Every ctest label the documentation names selects at least one test of this build.

Usage: check_labels.py SOURCE_ROOT BUILD_DIR CTEST

A label is "named" where a reader is told to run `ctest ... -L NAME`: in README.md, any
docs/**/*.md, or the comment of a tests/**/CMakeLists.txt. For each, `ctest -N -L ^NAME$`
(a label is a regular expression to ctest; anchored, `sim` does not count tests labelled
`simd`) must list a test: a label nobody gave any test selects nothing and exits 0, so a user
running it would believe the suite passed. Exit status 0 when every named label selects a test.
"""
import os
import re
import subprocess
import sys

NAMED = re.compile(r"ctest\b[^`\n]*?\s-L\s+([A-Za-z0-9_-]+)")


def documents(root):
    yield os.path.join(root, "README.md")
    for top, folder in (("docs", ".md"), ("tests", "CMakeLists.txt")):
        for d, _, files in os.walk(os.path.join(root, top)):
            for f in files:
                if f.endswith(folder):
                    yield os.path.join(d, f)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    root, build, ctest = sys.argv[1:]
    named = {}
    for path in documents(root):
        if not os.path.isfile(path):
            continue
        with open(path, encoding="utf-8", errors="replace") as fh:
            for n, line in enumerate(fh, 1):
                for label in NAMED.findall(line):
                    named.setdefault(label, "%s:%d" % (os.path.relpath(path, root), n))
    if not named:
        sys.exit("no `ctest -L NAME` found in the documentation: the check reads nothing")
    failed = 0
    for label, where in sorted(named.items()):
        out = subprocess.run([ctest, "--test-dir", build, "-N", "-L", "^%s$" % label],
                             capture_output=True, text=True)
        m = re.search(r"Total Tests: (\d+)", out.stdout)
        count = int(m.group(1)) if m else 0
        print("label %-10s %4d tests  (named in %s)" % (label, count, where))
        if out.returncode != 0 or count == 0:
            print("%s: `ctest -L %s` selects no test of this build" % (where, label))
            failed += 1
    sys.exit(1 if failed else 0)


main()
