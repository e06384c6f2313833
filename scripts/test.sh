#!/usr/bin/env bash
# The README's test command: installs what is missing, then checks formatting and lints and runs
# every test (the Vulkan ones on lavapipe, with the validation layer).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo fmt --all -- --check
cargo clippy --all-targets --locked -- -D warnings
cargo test --locked
