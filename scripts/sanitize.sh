#!/usr/bin/env bash
# AddressSanitizer + UBSan build of the wire protocol's parser and its fuzz (millions of random and
# mutated frames, fixed seed): configures build-asan with FORESIGHT_SANITIZE=ON, builds only the
# parser's test target and runs it; any memory error or undefined behaviour fails the run.
# FULL=1 also builds and runs gateway_tests (the gateway against the emulator) under the sanitizers.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-asan}
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFORESIGHT_SANITIZE=ON >/dev/null
targets=(--target protocol_fuzz_tests)
[[ "${FULL:-0}" == 1 ]] && targets+=(--target gateway_tests --target foresight)
cmake --build "$BUILD_DIR" -j"$(nproc)" "${targets[@]}"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
"$BUILD_DIR/bin/protocol_fuzz_tests"
if [[ "${FULL:-0}" == 1 ]]; then
  "$BUILD_DIR/bin/gateway_tests" --gtest_filter='Gateway.*:Protocol.*'
fi
echo "sanitize: no AddressSanitizer or UBSan finding"
