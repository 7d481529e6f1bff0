#!/usr/bin/env bash
# Coverage-guided fuzzing of every input format rtsim reads (fuzz/, libFuzzer + ASan + UBSan).
#
#   scripts/fuzz.sh --list               the targets, one a line
#   scripts/fuzz.sh TARGET SECONDS       fuzz TARGET for SECONDS from its seed corpus
#   scripts/fuzz.sh all SECONDS          every target in turn, SECONDS each
#
# Builds the `fuzz` preset when needed (clang: scripts/install-deps.sh --fuzz), writes the seed
# corpus (scripts/fuzz_seeds.py: shared scenes, configs, test data, recorded traces) into
# build/fuzz/seeds/TARGET, keeps the corpus it grows in build/fuzz/corpus/TARGET, and exits
# non-zero on any crash, leak, sanitizer report, timeout (10 s an input, wall-clock time) or
# out-of-memory (RTSIM_FUZZ_RSS_MB, default 4 GiB), with the reproducer in
# fuzz-findings/TARGET/ (crash-*, leak-*, timeout-*, oom-*).
# Replay one with build/fuzz/rtsim_fuzz_replay TARGET FILE; once fixed, copy it to
# tests/data/fuzz/TARGET/ so that the default test tier keeps it fixed.
# Each run appends a line of JSON (target, seconds it ran, executions, findings) to
# fuzz-findings/runs.jsonl.
#
# Environment: RTSIM_FUZZ_RUNS=N stops after N executions (or SECONDS, whichever comes first);
# RTSIM_FUZZ_JOB=NAME lets several runs of one target share its corpus at once, each with its
# own seeds folder and log (fuzz-findings/TARGET/last-run-NAME.log); RTSIM_FUZZ_RSS_MB sets the
# memory limit (default 4096).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build/fuzz"
export SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1

build_fuzz() {
  if ! command -v clang++-14 >/dev/null; then
    echo "fuzz: clang++-14 is missing; run scripts/install-deps.sh --fuzz" >&2
    exit 2
  fi
  if [[ ! -f "$build/build.ninja" ]]; then
    (cd "$root" && cmake --preset fuzz >/dev/null)
  fi
  (cd "$root" && cmake --build --preset fuzz --target rtsim_fuzz rtsim_fuzz_replay rtsim) >&2
}

list_targets() {
  # The replay program of any build lists the targets; build the fuzz one if none exists.
  local replay
  for replay in "$root/build/default/rtsim_fuzz_replay" "$build/rtsim_fuzz_replay"; do
    if [[ -x "$replay" ]]; then "$replay" --list | cut -f1; return; fi
  done
  build_fuzz
  "$build/rtsim_fuzz_replay" --list | cut -f1
}

fuzz_one() {
  local target=$1 seconds=$2
  local job=${RTSIM_FUZZ_JOB:+-$RTSIM_FUZZ_JOB}
  local seeds="$build/seeds/$target$job" corpus="$build/corpus/$target" findings="$root/fuzz-findings/$target"
  mkdir -p "$corpus" "$findings"
  rm -rf "$seeds"
  # Inputs up to 4 KiB (glTF and traces: 16 KiB; the glTF samples hold base64 buffers):
  # parsers' bugs live in small inputs, and a scene of 4 KiB is traced at ~300 inputs a second
  # under ASan where one of 32 KiB takes ~50. Larger seeds are cut at a line (NFF, OBJ) or left
  # out.
  local max_len=4096
  case $target in gltf|glb|ray_trace|mem_trace) max_len=16384 ;; esac
  python3 "$root/scripts/fuzz_seeds.py" "$target" "$seeds" --rtsim "$build/rtsim" --max-bytes "$max_len" >&2
  local log="$findings/last-run$job.log"
  echo "fuzz: $target for $seconds s (log: $log)" >&2
  local status=0 t0=$SECONDS
  # leak detection on, 10 s an input, RTSIM_FUZZ_RSS_MB of memory (default 4 GiB: the ASan and
  # libFuzzer runtime's own memory grows about 10 KB an execution on nff, while rtsim's heap, in
  # the replay driver, stays flat; README "Fuzzing").
  RTSIM_FUZZ_TARGET=$target ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/rtsim_fuzz" -max_total_time="$seconds" ${RTSIM_FUZZ_RUNS:+-runs=$RTSIM_FUZZ_RUNS} -timeout=10 -rss_limit_mb="${RTSIM_FUZZ_RSS_MB:-4096}" \
    -max_len="$max_len" -print_final_stats=1 -close_fd_mask=1 \
    -artifact_prefix="$findings/" "$corpus" "$seeds" >"$log" 2>&1 || status=$?
  local execs found
  execs=$(grep -oP 'stat::number_of_executed_units:\s*\K[0-9]+' "$log" | tail -1 || true)
  # Reproducers written by this run, as its own log names them (another job of the same target
  # may write into the folder at the same time).
  found=$(grep -c 'Test unit written to' "$log" || true)
  printf '{"target": "%s", "seconds": %s, "executions": %s, "status": %s, "findings": %s, "corpus": %s}\n' \
    "$target" "$((SECONDS - t0))" "${execs:-0}" "$status" "$found" "$(find "$corpus" -type f | wc -l)" \
    >>"$root/fuzz-findings/runs.jsonl"
  echo "fuzz: $target: ${execs:-0} executions in $((SECONDS - t0)) s, exit $status, $found new reproducer(s) in $findings" >&2
  if ((status != 0)); then
    grep -m1 -E 'ERROR: |==[0-9]+==|runtime error|Test unit written' "$log" >&2 || tail -20 "$log" >&2
    grep -E 'Test unit written to' "$log" >&2 || true
    return 1
  fi
}

case "${1:-}" in
  --list) list_targets ;;
  ""|-h|--help) sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *)
    [[ $# -eq 2 && $2 =~ ^[0-9]+$ ]] || { echo "usage: scripts/fuzz.sh TARGET|all SECONDS | --list" >&2; exit 2; }
    build_fuzz
    if [[ $1 == all ]]; then
      failed=0
      for t in $("$build/rtsim_fuzz_replay" --list | cut -f1); do fuzz_one "$t" "$2" || failed=1; done
      exit $failed
    fi
    "$build/rtsim_fuzz_replay" --list | cut -f1 | grep -qx "$1" ||
      { echo "fuzz: no target '$1' (scripts/fuzz.sh --list)" >&2; exit 2; }
    fuzz_one "$1" "$2"
    ;;
esac
