#!/usr/bin/env bash
# Installs every build and test dependency from Debian 12 packages. Idempotent: a no-op when all are present.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler libabsl-dev
  libspdlog-dev libfmt-dev prometheus-cpp-dev nlohmann-json3-dev libgeographiclib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  coinor-libipopt-dev
  libompl-dev
  clang-14 libclang-rt-14-dev
  python3 python3-grpcio python3-protobuf python3-pytest python3-venv python3-pip python3-setuptools
  python3-wheel python3-yaml
  yamllint shellcheck openssl
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
