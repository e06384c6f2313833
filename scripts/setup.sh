#!/usr/bin/env bash
# Installs what illum needs from the system and is missing: the Vulkan loader, Mesa's lavapipe
# (a CPU Vulkan driver, so the local renderer runs without a GPU), the Khronos validation layer
# (the tests run with it), Chromium (the test that opens `illum compare`'s report), OpenEXR's
# tools (the test that reads illum's EXR headers with `exrheader`), Slurm with munge (the test
# that runs a sharded render on a single-node Slurm it starts itself), and for `illum view`'s
# tests Xvfb plus the X11 libraries winit loads at run time (the headless commands need none
# of them).
# Safe to run again: it installs nothing that is already there.
set -euo pipefail

packages=(libvulkan1 mesa-vulkan-drivers vulkan-validationlayers chromium openexr slurm-wlm munge
    xvfb libx11-6 libx11-xcb1 libxcursor1 libxi6 libxrandr2 libxkbcommon-x11-0)

missing=()
if command -v dpkg-query >/dev/null 2>&1; then
    for p in "${packages[@]}"; do
        status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
        [[ $status == *"install ok installed"* ]] || missing+=("$p")
    done
else
    echo "setup: no dpkg here; install the Vulkan loader, a Vulkan driver (lavapipe or a GPU's)" >&2
    echo "setup: and the Khronos validation layer with your system's package manager." >&2
    exit 0
fi

if ((${#missing[@]} == 0)); then
    echo "setup: Vulkan loader, lavapipe, validation layer, Chromium, OpenEXR tools, Slurm and Xvfb present"
    exit 0
fi

echo "setup: installing ${missing[*]}"
if [[ $(id -u) -eq 0 ]]; then
    as_root=()
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    as_root=(sudo)
else
    cat >&2 <<MSG
setup: missing packages: ${missing[*]}
setup: run as root or with sudo, or ask an administrator to run:
setup:     apt-get install -y ${missing[*]}
setup: Without them only \`illum render --mode global\` (the CPU path tracer) works.
MSG
    exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
