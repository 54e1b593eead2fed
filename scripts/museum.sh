#!/usr/bin/env bash
# Installs what is missing, builds and opens the museum with its built-in collection.
# Without a display (a server, CI) it renders under Xvfb with Mesa's software Vulkan.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cargo build --bin hakka-museum
if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
  echo "no display found: running under Xvfb with software rendering"
  exec xvfb-run -a -s "-screen 0 1280x720x24" env WGPU_BACKEND=vulkan cargo run --bin hakka-museum -- "$@"
fi
exec cargo run --bin hakka-museum -- "$@"
