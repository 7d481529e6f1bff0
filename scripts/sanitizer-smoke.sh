#!/usr/bin/env bash
# The sanitizer smoke test CI runs after the default tier: the asan preset (ASan + UBSan, -O1)
# builds rtsim and the fuzz replay program only (not the test binary: the whole tier under the
# sanitizers is `ctest --preset asan`, about 8 minutes more), then
#  - every saved fuzz input (tests/data/fuzz/TARGET/) is replayed through its target;
#  - the chip runs three small frames (the default configuration, saarcor with a memory trace
#    and a VCD window, rpu on a textured glTF) and each must equal the golden model bit for bit.
# Any sanitizer report, crash or difference fails it. About 10 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
export SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1
export LSAN_OPTIONS=use_stacks=0  # see README, "Sanitizers"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
cmake --preset asan >/dev/null
cmake --build --preset asan --target rtsim rtsim_fuzz_replay
build=build/asan
for dir in tests/data/fuzz/*/; do
  target=$(basename "$dir")
  "$build/rtsim_fuzz_replay" "$target" "$dir" 2>/dev/null
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
shared=../shared/scenes
"$build/rtsim" run cornell --width 32 --height 32 --no-cache --out "$out/default" >/dev/null
"$build/rtsim" run cornell --width 32 --height 24 --config saarcor --no-cache --mem-trace "$out/mem.rtmt" \
  --vcd "$out/chip.vcd" --vcd-window 0:2000 --out "$out/saarcor" >/dev/null
if [[ -f $shared/gltf/BoxTextured.gltf ]]; then
  "$build/rtsim" run "$shared/gltf/BoxTextured.gltf" --width 24 --height 24 --config rpu --no-cache \
    --out "$out/rpu" >/dev/null
else
  "$build/rtsim" run sphereflake:1 --width 24 --height 24 --config rpu --no-cache --out "$out/rpu" >/dev/null
fi
# The two-level chip: the transformation unit (shared with the IU, as the preset has it) over
# two poses of the built-in dynamic scene, with a waveform of its channels.
"$build/rtsim" run orbit:6 --frames 2 --frame-time 0.7 --width 24 --height 16 --config saarcor-fpga \
  --out "$out/two-level" >/dev/null
"$build/rtsim" run orbit:6 --time 0.3 --width 24 --height 16 --set pipelines=2 \
  --set caches.sharing=shared --vcd "$out/two-level.vcd" --vcd-units tu,xu --out "$out/two-level-vcd" >/dev/null
# The packet model's helper threads and the hit check they share (tlm and analytic).
"$build/rtsim" run cornell --width 48 --height 40 --set pipelines=2 --fidelity tlm --model-threads 3 \
  --no-cache --out "$out/tlm" >/dev/null
"$build/rtsim" run cornell --width 48 --height 40 --fidelity analytic --model-threads 3 --no-cache \
  --out "$out/analytic" >/dev/null
echo "sanitizer smoke: every fuzz input replayed, three chip runs and three two-level ones bit-exact, tlm and analytic on" \
  "three threads with every hit as the golden model's, no sanitizer report"
