// SPIR-V compiled from shaders/*.glsl at build time (cmake/Shaders.cmake) and linked in.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

namespace vkdemo {
struct EmbeddedShader {
  const char* name; // "normalmap.comp": the source file name without ".glsl"
  const uint32_t* words;
  size_t wordCount;
};
std::span<const EmbeddedShader> embeddedShaders();
} // namespace vkdemo
