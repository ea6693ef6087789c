#!/usr/bin/env bash
# Installs every Debian package tipcast's build, tests and benchmarks need, from nothing.
# Idempotent: packages already installed are skipped, and `apt-get update` runs at most once.
set -euo pipefail

packages=(
  build-essential cmake make pkg-config git ca-certificates
  binutils  # ld.gold, which .ci/run links with
  libeigen3-dev libpng-dev  # recorded frames: grey PNG through libpng (core/src/png_frames.cpp)
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libboost-dev libboost-system-dev
  libyaml-cpp-dev libspdlog-dev libfmt-dev
  libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  python3
  clang libclang-rt-14-dev    # make fuzz: clang and its libFuzzer (tests/fuzz)
  chromium
)
# Node.js and npm build the dashboard and run the Node.js and browser tests. A Node.js that
# is already on the PATH (say from NodeSource, whose nodejs package bundles npm and
# conflicts with Debian's npm) is used as it is.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi
# Extra packages other parts of the suite add go in this list.
packages+=(${TIPCAST_EXTRA_PACKAGES:-})

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The dashboard's npm packages (server/web/package-lock.json), installed exactly as locked.
# Skipped when node_modules already matches the lock file.
web_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/server/web"
if [ -f "$web_dir/package-lock.json" ]; then
  stamp="$web_dir/node_modules/.package-lock.json"
  if [ ! -f "$stamp" ] || [ "$web_dir/package-lock.json" -nt "$stamp" ]; then
    echo "install-deps: npm ci in server/web"
    (cd "$web_dir" && npm ci --no-audit --no-fund --loglevel=error)
  else
    echo "install-deps: server/web npm packages present"
  fi
fi
