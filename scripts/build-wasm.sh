#!/usr/bin/env bash
# Builds the browser's module (wasm/, the crate hakka-web) with Debian's Rust for the web
# (rustc-web, cargo-web, rust-web-src: scripts/install-deps.sh installs them), which builds the
# standard library for wasm32-unknown-unknown from source; linked by wasm-ld-16. The native
# build keeps rustup's toolchain; this one has a target directory of its own beside it.
# Prints the module's path; `hakka-museum web` finds it there (or takes --wasm).
set -euo pipefail
cd "$(dirname "$0")/.."
WEB_RUSTC=$(dpkg -L rustc-web 2>/dev/null | grep '/bin/rustc$' | head -1 || true)
WEB_CARGO=$(dpkg -L cargo-web 2>/dev/null | grep '/bin/cargo$' | head -1 || true)
if [ -z "$WEB_RUSTC" ] || [ -z "$WEB_CARGO" ] || ! command -v wasm-ld-16 >/dev/null; then
  echo "the web build needs Debian's rustc-web, cargo-web, rust-web-src and lld-16: run scripts/install-deps.sh" >&2
  exit 1
fi
target="${CARGO_TARGET_DIR:-$PWD/target}"
out="$target/wasm"
# The lock file is made by the native cargo (its resolver keeps versions its rustc builds);
# --locked keeps the web cargo from moving it.
env CARGO_TARGET_DIR="$out" RUSTC="$WEB_RUSTC" RUSTC_BOOTSTRAP=1 \
  CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_LINKER=wasm-ld-16 \
  "$WEB_CARGO" build --locked --profile web -Zbuild-std=std,panic_abort \
  --target wasm32-unknown-unknown -p hakka-web >&2
echo "$out/wasm32-unknown-unknown/web/hakka_web.wasm"
