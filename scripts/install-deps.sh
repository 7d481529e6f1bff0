#!/usr/bin/env bash
# Install rtsim's build and test dependencies from Debian 12 packages. Idempotent: packages
# already installed are not fetched again, and apt-get update runs only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libsystemc-dev          # SystemC 2.3.4: the chip model
  libglm-dev              # vector math
  libtinygltf-dev         # glTF 2.0 loader
  libopenimageio-dev      # image files (PNG, EXR) and textures
  openimageio-tools python3-imath  # files OpenImageIO's and Imath's CMake configs check for
  nlohmann-json3-dev      # JSON reports
  libcli11-dev            # command line
  libtomlplusplus-dev     # TOML configuration
  libgtest-dev            # unit tests
  libembree-dev           # independent reference tracer for tests and benchmarks
  libtbb-dev              # threads (Embree, builders)
  libbenchmark-dev        # micro-benchmarks
  python3-matplotlib      # rtsim plot (scripts/rtsim_plot.py)
  slurm-wlm munge         # rtsim sweep --slurm and its test (scripts/slurm-local.sh)
  chromium                # rtsim report's test renders the page headless
)

# --fuzz: also clang and its sanitizer and libFuzzer runtimes (preset `fuzz`, scripts/fuzz.sh).
for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=(clang-14 libclang-rt-14-dev) ;;
    *) echo "install-deps: unknown option $arg (expected --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
