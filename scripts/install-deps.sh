#!/usr/bin/env bash
# Every Debian 12 package vkdemo's build and tests need (run as root, or with sudo).
# clang, libclang-rt-14-dev (ASan, UBSan, libFuzzer) and llvm-14 (llvm-symbolizer, for readable
# reports) are for CI's sanitizer build and fuzzers.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends \
  ca-certificates cmake g++ make pkg-config \
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools spirv-tools \
  libglm-dev libopenimageio-dev libcli11-dev libtbb-dev libgtest-dev libtinygltf-dev libembree-dev \
  fonts-dejavu-core \
  clang libclang-rt-14-dev llvm-14
