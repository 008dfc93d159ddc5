#!/usr/bin/env bash
# Installs the Debian 12 packages pevsched needs, only those that are missing, as root or
# through sudo. Safe to run again. Also the multicast route LCM needs, the repo's Python
# venv (.venv, PyPI's lcm, acnportal, ocpp); with --vtn also the OpenADR 3 VTN the openadr
# tests run against (built once into a cache, docs/openadr.md "Testing against a real VTN"):
# tools/run_tests.sh asks for it, tools/run_main.sh does not.
#   tools/setup.sh [--vtn] [--help]
set -euo pipefail
source "$(dirname "$0")/lib/usage.sh"
with_vtn=0
case "${1:-}" in
  -h|--help) usage; exit 0 ;;
  --vtn) with_vtn=1; shift ;;
esac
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
  libboost-dev libssl-dev postgresql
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

# openleadr-vtn 0.2.8 (crates.io) for test/openadr, built once into PEV_VTN_CACHE and reused
# while its binary is there. cargo install needs a Rust toolchain (rustup's; Debian 12's cargo
# is too old for this crate). A test peer, not a product: built at opt-level 1 without LTO,
# which roughly halves the build of the default release profile (9-10 minutes on a quiet
# 2-core machine, far more under load).
vtn_cache="${PEV_VTN_CACHE:-/var/cache/pevsched/vtn}"
if [ "$with_vtn" = 1 ] && [ ! -x "$vtn_cache/bin/openleadr-vtn" ]; then
  cargo="$(command -v cargo || echo "$HOME/.cargo/bin/cargo")"
  if [ -x "$cargo" ]; then
    echo "setup: building openleadr-vtn 0.2.8 into $vtn_cache (once)"
    start=$SECONDS
    as_root mkdir -p "$vtn_cache"
    as_root env CARGO_PROFILE_RELEASE_OPT_LEVEL=1 CARGO_PROFILE_RELEASE_LTO=false \
      CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 CARGO_PROFILE_RELEASE_DEBUG=false \
      "$cargo" install --locked openleadr-vtn --version 0.2.8 --features internal-oauth --root "$vtn_cache"
    # Its migrations beside it: test/openadr applies the two that PostgreSQL 15 refuses.
    src_dir="$(ls -d "${CARGO_HOME:-$HOME/.cargo}"/registry/src/*/openleadr-vtn-0.2.8 | head -1)"
    as_root cp -r "$src_dir/migrations" "$vtn_cache/"
    echo "setup: openleadr-vtn built in $((SECONDS - start)) s"
  else
    echo "setup: no cargo (install Rust with rustup): the OpenAdrVtn tests will fail until" \
         "openleadr-vtn is in $vtn_cache/bin" >&2
  fi
fi
