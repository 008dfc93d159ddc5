#!/usr/bin/env bash
# Installs the Debian 12 packages pevsched needs, only those that are missing, as root or
# through sudo. Safe to run again. Also the multicast route LCM needs and the repo's Python
# venv (.venv, PyPI's lcm).
#   tools/setup.sh [--help]
set -euo pipefail
source "$(dirname "$0")/lib/usage.sh"
case "${1:-}" in -h|--help) usage; exit 0 ;; esac
[ $# -eq 0 ] || usage_unknown setup "$1"

packages=(
  build-essential cmake pkg-config
  liblcm-dev liblcm-bin libglib2.0-dev liblcm-java libjchart2d-java default-jdk-headless
  libeigen3-dev coinor-libipopt-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  libgtest-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libsodium-dev
  libboost-dev libssl-dev openssl
  python3 python3-matplotlib python3-venv iproute2
  python3-pandas python3-requests python3-tz python3-typing-extensions python3-sklearn
  clang libfuzzer-14-dev libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@";
  else echo "setup: need root or sudo to run: $*" >&2; return 1; fi
}

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# LCM's udpm transport needs a multicast route; a machine without a default route has none.
if ! ip route show table all 2>/dev/null | grep -q '^multicast 224.0.0.0/4\|^224.0.0.0/4'; then
  as_root ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
fi

# LCM's Python module and acnportal (PyPI's, pinned in tools/python-requirements.txt) in a venv
# under the repo that also sees Debian's numpy, pandas, matplotlib and acnportal's other needs. Rebuilt only when missing, broken or re-pinned,
# so a second run costs one import.
here="$(cd "$(dirname "$0")/.." && pwd)"
venv="$here/.venv"
requirements="$here/tools/python-requirements.txt"
if ! cmp -s "$requirements" "$venv/pinned.txt" || ! "$venv/bin/python" -c 'import lcm, acnportal.acnsim, ocpp.v16, ocpp.v201, websockets' 2>/dev/null; then
  echo "setup: making $venv (lcm, acnportal, ocpp and websockets from PyPI, tools/python-requirements.txt)"
  rm -rf "$venv"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check --require-hashes -r "$requirements"
  cp "$requirements" "$venv/pinned.txt"
fi
