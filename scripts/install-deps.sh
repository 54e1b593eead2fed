#!/usr/bin/env bash
# Installs the system packages the museum needs on Debian/Ubuntu (skips what is there):
# build tools for Bevy's -sys crates, lld, Mesa's software Vulkan + Xvfb for rendering
# without a GPU or display, Chromium for the web build's browser test (and a font with Chinese in
# it for its pictures), and Debian's Rust for the web (rustc-web, cargo-web, rust-web-src, with
# lld-16's wasm-ld) that builds the browser's module (scripts/build-wasm.sh); the native build
# keeps rustup's toolchain.
set -euo pipefail
cd "$(dirname "$0")/.."
PACKAGES=(pkg-config libudev-dev libwayland-dev libxkbcommon-dev libx11-dev libxi-dev libxcursor-dev libxrandr-dev
          mesa-vulkan-drivers libvulkan1 xvfb xauth lld chromium fonts-wqy-microhei
          rustc-web cargo-web rust-web-src lld-16)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The Khronos glTF-Validator (npm) for the export tests.
if ! command -v node >/dev/null; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
if [ ! -d tools/gltf-validate/node_modules/gltf-validator ]; then
  (cd tools/gltf-validate && npm ci --no-audit --no-fund --silent)
fi
# The web build's viewer library (three.js) and its browser test's driver (playwright-core).
if [ ! -f web/node_modules/three/build/three.module.js ] || [ ! -d web/node_modules/playwright-core ]; then
  (cd web && npm ci --no-audit --no-fund --silent)
fi
