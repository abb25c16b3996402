// `vkdemo bake`: options and the job, shared by the command and its benchmark.
#pragma once
#include "core/maps/heightfield.h"
#include "core/bake/bake.h"
#include "core/mesh/tangents.h"

#include <cstdint>
#include <optional>
#include <string>

namespace vkdemo {

struct BakeOptions {
  std::string high, low, output;
  std::string size = "1024";
  BakeSpace space = BakeSpace::Tangent;
  std::optional<float> cageOffset;
  std::string cage;
  std::optional<float> maxDistance;
  int samples = 1;
  int padding = 16;
  std::string mask, heightOutput, gltfOutput;
  Convention convention = Convention::OpenGL;
  int bits = 16;
  TangentMethod tangents = TangentMethod::MikkTSpace;
  uint64_t maxBytes = 0; // 0: half of this machine's memory
};

struct BakeTimes {
  double loadMs = 0, bakeMs = 0, writeMs = 0, totalMs = 0;
  size_t rays = 0, misses = 0;
  float heightScale = 0;
};

// Bytes of memory a bake of width × height takes (the texel buffers, every one counted).
uint64_t bakeBytes(int width, int height);

// Loads, bakes, writes every output (each complete or absent). Returns where the time went.
BakeTimes runBake(const BakeOptions& options, bool quiet = false);

} // namespace vkdemo
