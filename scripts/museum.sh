#!/usr/bin/env bash
# Installs what is missing, builds and opens the museum with its built-in collection.
# Without a display (a server, CI) it renders under Xvfb with Mesa's software Vulkan.
# It builds what the test suite builds (`cargo test --all-features`), so the README's two
# commands share one build: cargo resolves the features of shared dependencies per command,
# and a plain `cargo build` would compile Bevy a second time for the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cargo test --all-features --no-run
BIN="${CARGO_TARGET_DIR:-target}/debug/hakka-museum"
if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
  echo "no display found: running under Xvfb with software rendering"
  exec xvfb-run -a -s "-screen 0 1280x720x24" env WGPU_BACKEND=vulkan "$BIN" "$@"
fi
exec "$BIN" "$@"
