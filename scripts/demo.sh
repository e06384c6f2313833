#!/usr/bin/env bash
# The README's render command: installs what is missing, builds illum and renders the embedded
# default scene (the notes' three materials) locally and globally into ./out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh || echo "demo: continuing without Vulkan: only the path tracer will render"
cargo run --release --locked -- "$@"
