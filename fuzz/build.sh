#!/usr/bin/env bash
# Builds the fuzz targets with clang (libFuzzer + ASan + UBSan) into build-fuzz/ (or
# $VVIS_FUZZ_BUILD_DIR) and writes the seed corpora into <build>/seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${VVIS_FUZZ_BUILD_DIR:-build-fuzz}"
cmake -S fuzz -B "$BUILD" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang >/dev/null
cmake --build "$BUILD" -j "${VVIS_JOBS:-$(nproc)}"
rm -rf "$BUILD/seeds"
"$BUILD/make_seeds" "$BUILD/seeds" "$PWD" "$PWD/../shared/data"
