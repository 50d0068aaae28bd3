#!/usr/bin/env bash
# Installs every Debian package scan2grasp needs to build, test and run.
# Idempotent: when all packages are present it only checks and exits; it runs
# `apt-get update` only when something is missing. Uses sudo when not root.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config python3
  libeigen3-dev libpcl-dev libembree-dev libfcl-dev
  libbullet-dev libbullet-extras-dev libosmesa6-dev libqhull-dev libcgal-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev libspdlog-dev
  libtbb-dev libsqlite3-dev libpng-dev libgtest-dev libgmock-dev libbenchmark-dev
  liburdfdom-tools libsdformat-dev
  libjs-three chromium chromium-driver python3-selenium
  slurmctld slurmd slurm-client munge
  meshlab xvfb xauth
  clang libclang-rt-14-dev llvm
)
# clang, libclang-rt-14-dev (libclang_rt.fuzzer/asan/ubsan) and llvm (llvm-symbolizer, for the file:line
# of sanitizer reports): the sanitizer and fuzzing build (`make test SANITIZE=...`, `make fuzz`).

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
