#!/usr/bin/env bash
# Installs the system packages the build needs (OpenCV headers and libclang for the `opencv`
# crate's binding generator) with apt where it can; otherwise prints the exact line to run.
set -euo pipefail
pkgs=(libopencv-dev clang libclang-dev pkg-config)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
line="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing system packages: ${missing[*]}"
  bash -c "$line"
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
  sudo bash -c "$line"
else
  echo "missing system packages: ${missing[*]}; run as root:" >&2
  echo "  $line" >&2
  exit 1
fi
