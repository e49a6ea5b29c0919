#!/usr/bin/env bash
# The README's test command: installs what is missing, builds with warnings
# as errors, and runs every test (unit, system over loopback, fuzz-corpus
# regressions, end-to-end on simulated recordings).
#   scripts/test.sh              normal build in build/
#   scripts/test.sh --sanitize   ASan + UBSan build in build-sanitize/
#   scripts/test.sh --tsan       ThreadSanitizer build in build-tsan/
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

build_dir="$root/build"
extra=(-DVLP_WERROR=ON -DVLP_BUILD_TESTS=ON)
if [ "${1:-}" = "--sanitize" ]; then
  build_dir="$root/build-sanitize"
  extra+=(-DVLP_SANITIZE=ON -DVLP_BUILD_BENCHMARKS=OFF)
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
elif [ "${1:-}" = "--tsan" ]; then
  build_dir="$root/build-tsan"
  extra+=(-DVLP_SANITIZE_THREAD=ON -DVLP_BUILD_BENCHMARKS=OFF)
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/tests/tsan.supp"
elif [ -n "${1:-}" ]; then
  echo "test.sh: unknown option '$1' (expected --sanitize or --tsan)" >&2
  exit 2
fi

"$root/scripts/build.sh" "$build_dir" "${extra[@]}"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" --timeout 600
