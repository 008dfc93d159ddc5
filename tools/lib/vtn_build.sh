# Sourced by tools/setup.sh: vtn_install CARGO ROOT builds openleadr-vtn 0.2.8 (internal-oauth)
# into ROOT with the dependency versions of the crate's own published Cargo.lock (--locked).
# A registry behind crates.io (a mirror or a snapshot) can lack a version that lock names: on
# 2026-12-22 this machine's index had webpki-roots up to 1.0.10 while the lock names 1.0.11, and
# `cargo install --locked` stops at resolution. Then the same build runs from a copy of the crate's
# source whose lock moves each missing version to the newest the registry offers for the same
# requirement (`cargo update --precise`, so nothing else moves), each move printed; at most 10.
# Needs as_root (setup.sh's) and the cargo profile in the environment.

vtn_cargo() { as_root env CARGO_PROFILE_RELEASE_OPT_LEVEL=1 CARGO_PROFILE_RELEASE_LTO=false \
  CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 CARGO_PROFILE_RELEASE_DEBUG=false "$@"; }

vtn_install() {
  local cargo="$1" root="$2" log src copy name locked cand i
  log=$(mktemp)
  if vtn_cargo "$cargo" install --locked openleadr-vtn --version 0.2.8 --features internal-oauth \
       --root "$root" 2>&1 | tee "$log"; [ "${PIPESTATUS[0]}" -eq 0 ]; then
    rm -f "$log"; return 0
  fi
  grep -q 'failed to select a version for the requirement' "$log" || { rm -f "$log"; return 1; }
  src="$(ls -d "${CARGO_HOME:-$HOME/.cargo}"/registry/src/*/openleadr-vtn-0.2.8 | head -1)"
  copy=$(mktemp -d)
  cp -r "$src/." "$copy/"
  for i in 1 2 3 4 5 6 7 8 9 10; do
    # error: failed to select a version for the requirement `NAME = "^1"` (locked to 1.0.11)
    # candidate versions found which didn't match: 1.0.10, 1.0.9, ...
    name=$(sed -n 's/.*failed to select a version for the requirement `\([^ ]*\) = .*(locked to \([^)]*\)).*/\1/p' "$log" | head -1)
    locked=$(sed -n 's/.*failed to select a version for the requirement `[^ ]* = .*(locked to \([^)]*\)).*/\1/p' "$log" | head -1)
    cand=$(sed -n 's/^candidate versions found which didn.t match: \([^,]*\).*/\1/p' "$log" | head -1)
    [ -n "$name" ] && [ -n "$locked" ] && [ -n "$cand" ] || { rm -rf "$log" "$copy"; return 1; }
    echo "setup: the registry has no $name $locked (openleadr-vtn 0.2.8's Cargo.lock); building with $cand"
    "$cargo" update --manifest-path "$copy/Cargo.toml" -p "$name@$locked" --precise "$cand" ||
      { rm -rf "$log" "$copy"; return 1; }
    if "$cargo" fetch --locked --manifest-path "$copy/Cargo.toml" > "$log" 2>&1; then
      vtn_cargo "$cargo" install --locked --path "$copy" --features internal-oauth --root "$root"
      local rc=$?
      rm -rf "$log" "$copy"
      return $rc
    fi
    cat "$log"
    grep -q 'failed to select a version for the requirement' "$log" || break
  done
  rm -rf "$log" "$copy"
  return 1
}
