#!/usr/bin/env bash
# Installs every Debian package swarmgrid's build and tests need. Run as root on a fresh
# machine; idempotent, and quick when everything is already installed.
set -euo pipefail

packages=(
  build-essential cmake git pkg-config
  libeigen3-dev nlohmann-json3-dev libcli11-dev
  libzmq3-dev cppzmq-dev libsqlite3-dev sqlite3 libcairo2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format clang libclang-rt-14-dev
  dpkg-dev systemd python3 python3-yaml python3-zmq iproute2
  ffmpeg
  libcpp-httplib-dev            # swarmgrid serve's HTTP server
  chromium chromium-driver      # the dashboard's browser test (headless, driven by chromedriver)
  slurm-wlm munge               # deploy/slurm's tests start a real single-node Slurm cluster
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: missing packages (${missing[*]}); run this script as root to install them" >&2
  exit 1
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
