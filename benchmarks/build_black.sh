#!/bin/sh
# Build the BLACK LTLf / LTLf-modulo-theory solver from source, with Debian packages only,
# for benchmarks/black_compare.py (issue 19, target 4).
#
#   sh benchmarks/build_black.sh SRC_DIR [BUILD_DIR]
#
# SRC_DIR is an unpacked snapshot of github.com/black-sat/black (v26.05 was measured); the
# vendored external/clipp and external/sanitizers-cmake must be present.  The binary ends up
# at BUILD_DIR/black (BUILD_DIR defaults to SRC_DIR/build).  CVC5 and MathSAT
# are not in Debian, so those backends are off; z3 and CryptoMiniSat are on.  Installing the
# packages needs root (apt-get); set SKIP_APT=1 when they are already there.  The compile is
# niced and uses two jobs: about six minutes on a two-core machine.
set -eu
SRC=${1:?usage: build_black.sh SRC_DIR [BUILD_DIR]}
BUILD=${2:-$SRC/build}
if [ "${SKIP_APT:-0}" != 1 ]; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        cmake g++ make libz3-dev libfmt-dev libtsl-hopscotch-map-dev \
        libcryptominisat5-dev nlohmann-json3-dev
fi
mkdir -p "$BUILD"
cmake -S "$SRC" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DGIT_UPDATE_SUBMODULES=OFF \
    -DENABLE_CVC5=OFF -DENABLE_MATHSAT=OFF -DENABLE_TESTS=OFF
nice -n 10 make -C "$BUILD" -j2
"$BUILD/black" --version | head -n 2
