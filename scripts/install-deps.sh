#!/usr/bin/env bash
# Every Debian 12 package vkdemo's build and tests need (run as root, or with sudo), and the
# Khronos glTF-Validator (npm) the tests run on the files `vkdemo tangents` writes.
# libglfw3-dev and libimgui-dev are the window's (vkdemo --window); xvfb (and xauth, which
# xvfb-run needs) give its tests a display.
# clang, libclang-rt-14-dev (ASan, UBSan, libFuzzer) and llvm-14 (llvm-symbolizer, for readable
# reports) are for CI's sanitizer build and fuzzers.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends \
  ca-certificates cmake g++ make pkg-config python3 \
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools spirv-tools \
  libglm-dev libopenimageio-dev libcli11-dev libtbb-dev libgtest-dev libtinygltf-dev libisal-dev zlib1g-dev \
  nlohmann-json3-dev libembree-dev \
  fonts-dejavu-core \
  libglfw3-dev libimgui-dev xvfb xauth \
  clang libclang-rt-14-dev llvm-14

# Node and npm for the validator: Debian's, unless some node is already installed (Debian's
# nodejs conflicts with one installed from elsewhere, e.g. in /usr/local).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  apt-get install -y --no-install-recommends nodejs npm
fi
# The validator at the version tools/package-lock.json pins, into tools/node_modules (git-ignored),
# not system-wide. CMake finds tools/validate-gltf.js; the tests fail without it.
(cd "$(dirname "$0")/../tools" && npm ci --no-audit --no-fund)
