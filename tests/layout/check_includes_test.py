#!/usr/bin/env python3
"""The include check refuses what it should: a small tree with one broken rule of each kind
must fail with the offending file:line, and the same tree repaired must pass.

Usage: check_includes_test.py CHECK_INCLUDES_PY
"""
import os
import subprocess
import sys
import tempfile

DESIGN = """
<!-- include-table: begin -->
| Folder | Purpose | May include | May use |
|---|---|---|---|
| `low` | bottom | — | — |
| `mid` | middle | `low` | `sqlite` |
| `top` | top | `low`, `mid` | — |
<!-- include-table: end -->
<!-- library-headers: begin -->
| Library | Headers |
|---|---|
| `system` | `unistd.h` |
| `sqlite` | `sqlite3.h` |
<!-- library-headers: end -->
<!-- include-exceptions: begin -->
<!-- include-exceptions: end -->
"""

GOOD = {
    "low/a.h": "#pragma once\n#include <vector>\n",
    "mid/b.h": '#pragma once\n#include "low/a.h"\n',
    "mid/b.cpp": '#include "mid/b.h"\n#include <sqlite3.h>\n#include <unistd.h>\n',
    "top/c.cpp": '#include "mid/b.h"\n#include "low/a.h"\n',
}

BROKEN = [
    # (files added to the good tree, expected fragment of the report)
    ({"low/a.cpp": '#include "low/a.h"\n#include "mid/b.h"\n'},
     "low/a.cpp:2: #include \"mid/b.h\": 'low' may not include 'mid'"),
    ({"top/d.cpp": "#include <sqlite3.h>\n"}, "top/d.cpp:1: #include <sqlite3.h>: 'top' may not use sqlite"),
    ({"top/e.cpp": "#include <curl/curl.h>\n"},
     "top/e.cpp:1: #include <curl/curl.h>: <curl/curl.h> is not in the library table"),
    ({"other/f.cpp": "\n"}, "other/f.cpp:1: folder 'other' is not in the dependency table"),
    ({"top/g.cpp": '#include "top/missing.h"\n'},
     "top/g.cpp:1: #include \"top/missing.h\": no such file in the tree"),
    ({"mid/x.h": '#pragma once\n#include "mid/y.h"\n', "mid/y.h": '#pragma once\n#include "mid/x.h"\n'},
     "include cycle between mid/x, mid/y"),
    # A library that arrives through another folder's headers, which may use it, into a folder
    # that may not: reported at the include with the chain it came through.
    ({"mid/h.h": "#pragma once\n#include <sqlite3.h>\n", "mid/k.h": '#pragma once\n#include "mid/h.h"\n',
      "top/t.cpp": '#include "low/a.h"\n#include "mid/k.h"\n'},
     "top/t.cpp:2: #include \"mid/k.h\": brings <sqlite3.h> (sqlite, through mid/k.h -> mid/h.h) into 'top', which may not use sqlite"),
]


def write(root, files):
    for path, text in files.items():
        full = os.path.join(root, path)
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "w") as f:
            f.write(text)


def run(check, root):
    r = subprocess.run([sys.executable, check, root, os.path.join(root, "design.md")],
                       capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


def main():
    check = sys.argv[1]
    failures = 0
    with tempfile.TemporaryDirectory() as root:
        write(root, dict(GOOD, **{"design.md": DESIGN}))
        code, out = run(check, root)
        if code != 0:
            print("the good tree was refused:\n" + out)
            failures += 1
        for added, expected in BROKEN:
            with tempfile.TemporaryDirectory() as broken:
                write(broken, dict(GOOD, **{"design.md": DESIGN}, **added))
                code, out = run(check, broken)
                if code == 0 or expected not in out:
                    print("%s: expected a failure saying\n  %s\ngot (exit %d):\n%s"
                          % (", ".join(sorted(added)), expected, code, out))
                    failures += 1
        # The same headers included where the library is allowed pass: mid may use sqlite.
        with tempfile.TemporaryDirectory() as allowed:
            write(allowed, dict(GOOD, **{"design.md": DESIGN, "mid/h.h": "#pragma once\n#include <sqlite3.h>\n",
                                         "mid/c.cpp": '#include "mid/h.h"\n'}))
            code, out = run(check, allowed)
            if code != 0:
                print("a library used where it is allowed was refused:\n" + out)
                failures += 1
        # An exception that is no longer needed fails too.
        with tempfile.TemporaryDirectory() as stale:
            design = DESIGN.replace("<!-- include-exceptions: end -->",
                                    "- `top/c.cpp` `<sqlite3.h>`: stale\n<!-- include-exceptions: end -->")
            write(stale, dict(GOOD, **{"design.md": design}))
            code, out = run(check, stale)
            if code == 0 or "no longer needed" not in out:
                print("a stale exception was not reported:\n" + out)
                failures += 1
    print("%d case(s) failed" % failures if failures else "every broken rule was reported")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
