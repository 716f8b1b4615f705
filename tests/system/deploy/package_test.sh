#!/usr/bin/env bash
# Builds the .deb with CPack from the build tree, unpacks it into a scratch root with dpkg -x
# and runs the packaged swarmgrid from there. Also checks `cmake --install` into a prefix.
# Usage: package_test.sh BUILD_DIR
set -euo pipefail
build=$1
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

for tool in cpack dpkg-deb; do
  command -v "$tool" >/dev/null || fail "$tool is not installed (apt-get install dpkg-dev cmake)"
done

# 1. cmake --install into a prefix.
cmake --install "$build" --prefix "$scratch/prefix" >/dev/null
[ -x "$scratch/prefix/bin/swarmgrid" ] || fail "cmake --install put no swarmgrid in PREFIX/bin"
[ -f "$scratch/prefix/share/doc/swarmgrid/README.md" ] || fail "no README in share/doc/swarmgrid"
[ -f "$scratch/prefix/share/doc/swarmgrid/operations.md" ] || fail "no operations.md in share/doc"
"$scratch/prefix/bin/swarmgrid" --version | grep -q '^sim_version: ' \
  || fail "installed swarmgrid --version prints no sim_version"
echo "ok: cmake --install -> $scratch/prefix/bin/swarmgrid"

# 2. cpack -G DEB, output outside the build tree.
(cd "$build" && cpack -G DEB -B "$scratch/pkg" >"$scratch/cpack.log" 2>&1) \
  || { cat "$scratch/cpack.log" >&2; fail "cpack -G DEB failed"; }
deb=$(ls "$scratch"/pkg/*.deb 2>/dev/null | head -n1)
[ -n "$deb" ] || fail "cpack produced no .deb"
echo "ok: built $(basename "$deb") ($(stat -c %s "$deb") bytes)"

depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for lib in libzmq5 libsqlite3-0 libcairo2 libstdc++6 libc6; do
  echo "$depends" | tr ',' '\n' | sed 's/^ *//; s/ .*//' | grep -qxF "$lib" \
    || fail ".deb does not depend on $lib"
done
[ "$(dpkg-deb -f "$deb" Package)" = swarmgrid ] || fail "package name is not swarmgrid"

# 3. Unpack into a scratch root and run it (libraries come from the system paths).
dpkg -x "$deb" "$scratch/root"
exe="$scratch/root/usr/bin/swarmgrid"
[ -x "$exe" ] || fail "the .deb has no /usr/bin/swarmgrid"
"$exe" --version | tee "$scratch/version.txt"
grep -q '^swarmgrid ' "$scratch/version.txt" || fail "packaged swarmgrid --version is wrong"
"$exe" coordinator --help | grep -q -- '--db' || fail "packaged swarmgrid coordinator --help"
for f in README.md operations.md deploy/systemd/swarmgrid-coordinator.service \
         deploy/slurm/swarmgrid.sbatch deploy/kubernetes/coordinator.yaml; do
  [ -f "$scratch/root/usr/share/doc/swarmgrid/$f" ] || fail "the .deb lacks share/doc/swarmgrid/$f"
done
echo "ok: dpkg -x + swarmgrid --version from the package"
