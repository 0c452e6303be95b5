#!/usr/bin/env bash
# Install the Debian 12 packages rinskit needs to build and test. Run as root.
# Skips apt entirely when everything is already there.
set -euo pipefail
pkgs=(cmake g++ make ccache libeigen3-dev libfmt-dev libtomlplusplus-dev nlohmann-json3-dev
      libcli11-dev libxsimd-dev libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox
      clang-14 libclang-rt-14-dev libfuzzer-14-dev  # the fuzz targets (scripts/fuzz.sh)
      python3 python3-dev pybind11-dev python3-numpy python3-matplotlib python3-distributed python3-pytest
      python3-venv python3-setuptools python3-wheel python3-pip git  # `pip install .` (scripts/pip-check.sh)
      chromium fonts-dejavu-core)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
