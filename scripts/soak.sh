#!/usr/bin/env bash
# The kiosk's soak, headless: visitors try cardigans on in the booths and leave, the attract loop
# plays and empties the booths, cycle after cycle for MINUTES (default 60); prints the resident
# memory after each cycle (the curve) and fails if it grew by 5 % or more after the warm-up, or
# if any booth's work failed. Usage: bash scripts/soak.sh [MINUTES]
set -euo pipefail
cd "$(dirname "$0")/.."
export HAKKA_SOAK_MINUTES="${1:-60}"
echo "soaking the kiosk for $HAKKA_SOAK_MINUTES minutes (building the app's tests first)" >&2
cargo test --all-features --test app kiosk::the_kiosk_soaks_with_its_memory_flat -- --exact --nocapture \
  | sed -un 's/.*\(soak:.*\)/\1/p'
