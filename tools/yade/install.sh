#!/usr/bin/env bash
# Install YADE, the DEM code the source study used, for the cross-check of
# docs/validation.md: Debian's `yade` package (2023.02a on Debian 12).
# Needs root (or sudo) and apt-get; not part of the study or of its tests.
set -euo pipefail
if command -v yade >/dev/null; then
    echo "yade is installed: $(command -v yade)"
    exit 0
fi
SUDO=""
[[ $(id -u) -eq 0 ]] || SUDO=sudo
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q yade
yade --version
