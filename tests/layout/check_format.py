#!/usr/bin/env python3
"""Every C++ source of the tree is formatted as .clang-format says.

Usage: check_format.py CLANG_FORMAT SOURCE_ROOT

Runs `clang-format --dry-run -Werror` on every .h, .hpp and .cpp file outside build trees
(folders holding a CMakeCache.txt) and hidden folders, and prints the files that differ
(with clang-format's own messages). Exit status 0 when none differs, 1 otherwise. Fix with
`clang-format -i FILE`.
"""
import os
import subprocess
import sys


def sources(root):
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(
            d for d in dirnames
            if not d.startswith(".") and not os.path.exists(os.path.join(dirpath, d, "CMakeCache.txt")))
        for f in sorted(filenames):
            if f.endswith((".h", ".hpp", ".cpp")):
                yield os.path.join(dirpath, f)


def main():
    clang_format, root = sys.argv[1], os.path.abspath(sys.argv[2])
    files = list(sources(root))
    bad = []
    for i in range(0, len(files), 50):
        batch = files[i:i + 50]
        r = subprocess.run([clang_format, "--dry-run", "-Werror", *batch], cwd=root,
                           capture_output=True, text=True)
        if r.returncode != 0:
            for f in batch:
                one = subprocess.run([clang_format, "--dry-run", "-Werror", f], cwd=root,
                                     capture_output=True, text=True)
                if one.returncode != 0:
                    bad.append(os.path.relpath(f, root))
                    sys.stdout.write(one.stderr)
    for f in bad:
        print("not formatted: %s (clang-format -i %s)" % (f, f))
    if bad:
        print("%d of %d files differ from .clang-format" % (len(bad), len(files)))
        return 1
    print("%d files formatted as .clang-format says" % len(files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
