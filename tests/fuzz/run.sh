#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time from its committed corpus:
#   tests/fuzz/run.sh TARGET SECONDS [BUILD_DIR]
# TARGET is a folder of tests/fuzz (image, ...), built as BUILD_DIR/tests/fuzz/fuzz_TARGET by a
# configure with -DVKDEMO_FUZZ=ON (BUILD_DIR defaults to build-san, the one .ci/run makes).
# Inputs it finds go to a scratch folder, so the committed corpus only changes by hand; a crash
# leaves its input in BUILD_DIR/fuzz-TARGET-crashes/ and fails the run.
set -euo pipefail
target=${1:?usage: run.sh TARGET SECONDS [BUILD_DIR]}
seconds=${2:?usage: run.sh TARGET SECONDS [BUILD_DIR]}
build=${3:-build-san}
root="$(cd "$(dirname "$0")/../.." && pwd)"
fuzzer="$build/tests/fuzz/fuzz_$target"
corpus="$root/tests/fuzz/$target/corpus"
[ -x "$fuzzer" ] || { echo "run.sh: $fuzzer not built (configure with -DVKDEMO_FUZZ=ON)" >&2; exit 2; }
[ -d "$corpus" ] || { echo "run.sh: no corpus folder $corpus" >&2; exit 2; }
# shellcheck source=../sanitizers/env.sh
source "$root/tests/sanitizers/env.sh"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
crashes="$build/fuzz-$target-crashes"
mkdir -p "$crashes"
log="$build/fuzz-$target.log"
# The decoders print their own complaints about broken files: kept in the log, not on screen.
# One allocation over 2 GiB is a finding (-malloc_limit_mb). The process's RSS only grows
# (ASan's quarantine, the libraries' caches: 2 GiB after 300 inputs whose live heap was 55 MB),
# so its limit is the machine's, not one input's.
if "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=6144 -malloc_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$crashes/" "$scratch" "$corpus" >"$log" 2>&1; then
  echo "fuzz $target: $(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}') inputs in ${seconds} s, no finding (log: $log)"
else
  tail -n 60 "$log" >&2
  echo "fuzz $target: FAILED, the input is in $crashes/ (log: $log)" >&2
  exit 1
fi
