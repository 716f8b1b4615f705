#!/usr/bin/env python3
"""Checks every #include of the tree against the dependency table of docs/design.md.

Usage: check_includes.py SOURCE_ROOT [DESIGN_MD]

The design document holds three marked blocks this script reads (and nothing else):
  include-table      | module | purpose | may include | may use |   (one row per top-level folder)
  library-headers    | library | headers |                     (what `may use` names)
  include-exceptions - `file` -> `<header>`  or  - cycle: `a/x` `a/y` ...
A quoted include must resolve to a file of the tree whose folder the including folder may
include; an angle-bracket include must be a C++ standard header (no extension, no folder), a
POSIX header of the table's `system` row, or a header of a library the folder may use. A
library header that arrives through another folder's header (transitively, e.g. <Eigen/Dense>
behind "strategy/strategy.h") counts as included by the folder that includes that header, so
it too must be in the including folder's row. The files (a header and its .cpp together) must
not include each other in a cycle. Every failure
is printed as file:line: reason; an exception that is no longer needed fails too, so the list
only shrinks. Exit status 0 when the tree follows the table, 1 otherwise.
"""
import os
import re
import sys

SOURCE_EXTENSIONS = (".h", ".hpp", ".cpp", ".cc", ".in")
# Headers the build writes (common/CMakeLists.txt); they belong to the folder they are named in.
GENERATED = {"common/release.h", "common/version_build.h"}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def block(text, name):
    m = re.search(r"<!-- %s: begin -->(.*?)<!-- %s: end -->" % (name, name), text, re.S)
    if not m:
        sys.exit("docs/design.md has no '%s' block (<!-- %s: begin --> ... end -->)" % (name, name))
    return m.group(1)


def table_rows(text):
    rows = []
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("|") or re.match(r"^\|[\s\-|:]+\|$", line):
            continue
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows[1:]  # the first row is the header


def names(cell):
    """`a`, `b` (planned) -> ['a', 'b']; an em dash or empty cell -> []."""
    return re.findall(r"`([^`]+)`", cell)


def read_design(path):
    text = open(path, encoding="utf-8").read()
    modules = {}
    for row in table_rows(block(text, "include-table")):
        if len(row) < 4:
            sys.exit("%s: include-table row with fewer than 4 cells: %s" % (path, row))
        module = names(row[0])[0]
        modules[module] = {"include": set(names(row[2])), "use": set(names(row[3]))}
    libraries = {}
    for row in table_rows(block(text, "library-headers")):
        libraries[names(row[0])[0]] = names(row[1])
    exceptions = {"headers": {}, "cycles": []}
    for line in block(text, "include-exceptions").splitlines():
        line = line.strip()
        if not line.startswith("- "):
            continue
        ticks = names(line)
        if line.startswith("- cycle:"):
            exceptions["cycles"].append(frozenset(ticks))
        elif len(ticks) >= 2:
            exceptions["headers"].setdefault(ticks[0], set()).update(
                t.strip("<>") for t in ticks[1:])
    return modules, libraries, exceptions


def source_files(root):
    for dirpath, dirnames, filenames in os.walk(root):
        rel = os.path.relpath(dirpath, root)
        # Build trees (any folder holding a CMakeCache.txt), git data and the stored results.
        dirnames[:] = sorted(
            d for d in dirnames
            if not d.startswith(".") and not os.path.exists(os.path.join(dirpath, d, "CMakeCache.txt"))
            and os.path.normpath(os.path.join(rel, d)) != os.path.join("docs", "results"))
        for f in sorted(filenames):
            if f.endswith(SOURCE_EXTENSIONS):
                yield os.path.normpath(os.path.join(rel, f))


def module_of(path):
    return path.split(os.sep)[0] if os.sep in path else "."


def library_of(header, libraries):
    for library, patterns in libraries.items():
        for p in patterns:
            if header == p or (p.endswith("/") and header.startswith(p)):
                return library
    return None


def unit(path):
    return os.path.splitext(path)[0]


def cycles(graph):
    """Strongly connected components with more than one unit (Tarjan, iterative)."""
    index, low, on_stack, stack, result, counter = {}, {}, set(), [], [], [0]
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = counter[0]
        counter[0] += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter[0]
                    counter[0] += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = set()
                while True:
                    n = stack.pop()
                    on_stack.discard(n)
                    component.add(n)
                    if n == node:
                        break
                if len(component) > 1:
                    result.append(frozenset(component))
    return result


def main():
    root = os.path.abspath(sys.argv[1])
    design = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "docs", "design.md")
    modules, libraries, exceptions = read_design(design)
    errors = []

    # The table itself: only known names, and no cycle between modules.
    for m, row in modules.items():
        for dep in row["include"]:
            if dep not in modules:
                errors.append("%s: module '%s' may include '%s', which is not in the table" % (design, m, dep))
        for lib in row["use"]:
            if lib not in libraries:
                errors.append("%s: module '%s' may use '%s', which is not in the library table" % (design, m, lib))
    module_graph = {m: {d for d in row["include"] if d != m} for m, row in modules.items()}
    for c in cycles(module_graph):
        errors.append("%s: the table has a cycle between modules %s" % (design, ", ".join(sorted(c))))

    files = list(source_files(root))
    known = set(files)
    graph = {}
    used_exceptions = set()
    # One pass reads every file: its quoted includes resolved to files of the tree, its angle
    # includes resolved to libraries.
    quoted, angled = {}, {}
    for path in files:
        quoted[path], angled[path] = [], []
        with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
            for number, line in enumerate(f, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                kind, header = m.groups()
                where = "%s:%d: %s" % (path, number, line.strip())
                if kind == '"':
                    # As the compiler looks: beside the file, then the root, then tests/support.
                    candidates = [os.path.normpath(os.path.join(os.path.dirname(path), header)),
                                  os.path.normpath(header),
                                  os.path.normpath(os.path.join("tests", "support", header))]
                    target = next((c for c in candidates if c in known), None)
                    if target is None and header not in GENERATED:
                        errors.append("%s: no such file in the tree" % where)
                    if target is not None:
                        quoted[path].append((where, target))
                    continue
                angled[path].append((where, header, library_of(header, libraries)))

    # The libraries a file brings along: its own angle includes and, through its quoted
    # includes, theirs; each with the chain of files it came through (memoised; a cycle is
    # reported below and adds nothing twice).
    brought, visiting = {}, set()

    def libraries_through(path):
        if path in brought:
            return brought[path]
        if path in visiting:
            return {}
        visiting.add(path)
        found = {}
        for _, header, library in angled[path]:
            if library is not None and library != "system":
                found.setdefault(library, (header, [path]))
        for _, target in quoted[path]:
            for library, (header, chain) in libraries_through(target).items():
                found.setdefault(library, (header, [path] + chain))
        visiting.discard(path)
        brought[path] = found
        return found

    for path in files:
        module = module_of(path)
        if module not in modules:
            errors.append("%s:1: folder '%s' is not in the dependency table of docs/design.md" % (path, module))
            continue
        row = modules[module]
        graph.setdefault(unit(path), set())
        for where, target in quoted[path]:
            to = module_of(target)
            if to != module and to not in row["include"]:
                errors.append("%s: '%s' may not include '%s' (docs/design.md, dependency table)" % (where, module, to))
            if unit(target) != unit(path):
                graph[unit(path)].add(unit(target))
            if to == module:
                continue  # the folder's own headers are checked where they include
            for library, (header, chain) in sorted(libraries_through(target).items()):
                if library in row["use"]:
                    continue
                if header in exceptions["headers"].get(path, ()):
                    used_exceptions.add((path, header))
                    continue
                errors.append("%s: brings <%s> (%s, through %s) into '%s', which may not use %s "
                              "(docs/design.md, dependency table)"
                              % (where, header, library, " -> ".join(chain), module, library))
        for where, header, library in angled[path]:
            if library is None:
                if "/" not in header and "." not in header:
                    continue  # the C++ standard library
                errors.append("%s: <%s> is not in the library table of docs/design.md" % (where, header))
                continue
            if library == "system" or library in row["use"]:
                continue
            if header in exceptions["headers"].get(path, ()):
                used_exceptions.add((path, header))
                continue
            errors.append("%s: '%s' may not use %s (docs/design.md, dependency table)" % (where, module, library))

    for c in cycles(graph):
        if c in exceptions["cycles"]:
            used_exceptions.add(c)
            continue
        errors.append("%s:1: include cycle between %s" % (sorted(c)[0], ", ".join(sorted(c))))
    for path, headers in exceptions["headers"].items():
        for h in headers:
            if (path, h) not in used_exceptions:
                errors.append("%s: the exception %s -> <%s> is no longer needed: delete it" % (design, path, h))
    for c in exceptions["cycles"]:
        if c not in used_exceptions:
            errors.append("%s: the cycle exception %s is no longer needed: delete it" % (design, " ".join(sorted(c))))

    for e in errors:
        print(e)
    if errors:
        print("%d include rule(s) broken" % len(errors))
        return 1
    print("%d files follow the dependency table of %s" % (len(files), os.path.relpath(design, root)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
