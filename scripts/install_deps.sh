#!/usr/bin/env bash
# Installs what fdem needs to build and test on Debian 12, skipping packages already present.
#   bash scripts/install_deps.sh          # g++ cmake ninja-build pkg-config libeigen3-dev catch2
#                                         # libbenchmark-dev gnuplot-nox python3-vtk9
#                                         # libtomlplusplus-dev libcli11-dev
#   bash scripts/install_deps.sh --tsan   # also clang and libomp-dev (for the tsan preset)
# Runs apt-get update only when something is missing. Works as root, or through sudo if present.
set -euo pipefail

# python3-vtk9: the VTK reader test (tests/vtk/check_vtk.py) reads fdem's VTK files with VTK.
# toml++ (scene files) and CLI11 (the runner's and the examples' options) are only for fdem's own
# programs and tests: the library needs neither.
packages=(g++ cmake ninja-build pkg-config libeigen3-dev catch2 libbenchmark-dev gnuplot-nox
  python3-vtk9 libtomlplusplus-dev libcli11-dev)
for arg in "$@"; do
  case "$arg" in
    --tsan) packages+=(clang libomp-dev) ;;
    -h | --help)
      sed -n '2,7p' "$0"
      exit 0
      ;;
    *)
      echo "install_deps.sh: unknown argument '$arg'" >&2
      exit 2
      ;;
  esac
done

missing=()
for pkg in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$pkg")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install_deps.sh: all present (${packages[*]})"
  exit 0
fi

if [[ "$(id -u)" -eq 0 ]]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install_deps.sh: missing ${missing[*]}; need root or sudo to install them" >&2
  exit 1
fi

echo "install_deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -q --no-install-recommends "${missing[@]}"
