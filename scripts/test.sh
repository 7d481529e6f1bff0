#!/usr/bin/env bash
# Install dependencies, build (preset "default": RelWithDebInfo) and run the default test suite.
# Extra arguments go to ctest (e.g. -R Loader, or --preset long for the long tests).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
export SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1
cmake --preset default
cmake --build --preset default
if [[ $# -gt 0 && $1 == --preset ]]; then
  ctest "$@"
else
  ctest --preset default "$@"
fi
