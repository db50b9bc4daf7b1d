#!/usr/bin/env bash
# Installs the Debian 12 packages ivmotion needs, only those that are missing
# (so that a machine that has them all needs no network). With --tests, also
# what only the tests need: LinuxCNC's interpreter (rs274), the oracle of the
# G-code reader's tests (tests/test_gcode_reader.cpp), without its recommends
# (a desktop's worth of packages the standalone interpreter does not use).
set -euo pipefail
with_tests=0
[ "${1:-}" = "--tests" ] && with_tests=1
test_packages=(
  linuxcnc-uspace         # rs274: the G-code oracle of tests/test_gcode_reader.cpp
)
packages=(
  g++ cmake ninja-build pkg-config
  libboost-dev            # Boost.Interval (interval type), Boost.Spirit X3 (grammar)
  libeigen3-dev           # matrices, midpoint preconditioners
  libnlopt-cxx-dev        # point refinement of witnesses
  libcli11-dev            # command line
  nlohmann-json3-dev      # JSON reports
  libfmt-dev              # text output
  libgtest-dev libgmock-dev libbenchmark-dev   # tests, benchmarks
  libmpfr-dev libgmp-dev  # high-precision reference values in tests
  gnuplot-nox             # --plot
  clang libclang-rt-14-dev  # libFuzzer target of the parser
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
missing_tests=()
if ((with_tests)); then
  for p in "${test_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing_tests+=("$p")
  done
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
if ((${#missing[@]} + ${#missing_tests[@]})); then $SUDO apt-get update -qq; fi
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi
if ((${#missing_tests[@]})); then
  echo "installing (tests only): ${missing_tests[*]}"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing_tests[@]}"
fi
