#include "cli/bake_command.h"

#include "cli/commands.h"
#include "cli/option_checks.h"
#include "core/bake/baked_gltf.h"
#include "core/gltf/gltf_loader.h"
#include "core/io/image_io.h"
#include "core/io/output_file.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <regex>
#include <unistd.h>

namespace vkdemo {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

void parseSize(const std::string& text, int& width, int& height) {
  std::smatch m;
  static const std::regex square("([0-9]{1,9})"), rect("([0-9]{1,9})x([0-9]{1,9})");
  if (std::regex_match(text, m, square)) width = height = std::stoi(m[1]);
  else if (std::regex_match(text, m, rect)) width = std::stoi(m[1]), height = std::stoi(m[2]);
  else throw UsageError("--size " + text + ": expected N or WxH, e.g. 2048 or 2048x1024");
  if (width < 1 || height < 1) throw UsageError("--size " + text + ": width and height must be at least 1");
  if (width > kMaxBakeSide || height > kMaxBakeSide)
    throw UsageError("--size " + text + ": at most " + std::to_string(kMaxBakeSide) + " texels a side");
}

// The loader's warnings, printed by the caller once the mesh is known to be usable.
Scene loadMesh(const std::string& path, TangentMethod tangents, uint64_t maxBytes, std::vector<std::string>& warnings) {
  GltfLoadReport report;
  Scene scene = foldingLibraryStderr([&] { return loadGltf(path, &report, tangents, maxBytes); });
  warnings = std::move(report.warnings);
  return scene;
}

void printWarnings(const std::vector<std::string>& warnings, bool skipTangentFrames = false) {
  for (const std::string& w : warnings)
    // A detailed mesh needs no tangent frames: that it has no uvs to make them from is no news.
    if (!skipTangentFrames || w.find("no tangent frame") == std::string::npos)
      std::fprintf(stderr, "vkdemo: warning: %s\n", w.c_str());
}

bool hasUvArea(const Mesh& mesh) {
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const glm::vec2 a = mesh.vertices[mesh.indices[t]].uv, b = mesh.vertices[mesh.indices[t + 1]].uv,
                    c = mesh.vertices[mesh.indices[t + 2]].uv;
    const glm::vec2 e1 = b - a, e2 = c - a;
    if (e1.x * e2.y - e1.y * e2.x != 0.0f) return true;
  }
  return false;
}

// Progress on a terminal as a bar redrawn in place; in logs and pipes, a plain line a quarter.
struct ProgressPrinter {
  bool tty = isatty(STDERR_FILENO);
  int lastQuarter = 0, lastPercent = -1;
  void operator()(double fraction) {
    const int percent = int(100.0 * fraction);
    if (tty) {
      if (percent == lastPercent) return;
      lastPercent = percent;
      const int filled = percent * 40 / 100;
      std::fprintf(stderr, "\rbake [%s%s] %3d%%", std::string(filled, '#').c_str(), std::string(40 - filled, '.').c_str(), percent);
      if (percent == 100) std::fprintf(stderr, "\n");
    } else if (percent / 25 > lastQuarter) {
      lastQuarter = percent / 25;
      std::fprintf(stderr, "bake: %d%% of the rays cast\n", lastQuarter * 25);
    }
  }
};

uint16_t unorm(float c, float max) { return uint16_t(std::floor(std::clamp(c, 0.0f, 1.0f) * max + 0.5f)); }

// The normal map's rows in the file's sample type (SPEC.md §1 encoding).
void writeNormals(ImageFileWriter& writer, const BakeResult& r, int bits, bool isFloat) {
  const size_t texels = size_t(r.width) * r.height;
  if (isFloat) {
    std::vector<float> rgb(3 * texels);
    for (size_t k = 0; k < texels; ++k)
      for (int c = 0; c < 3; ++c) rgb[3 * k + c] = 0.5f * r.normals[k][c] + 0.5f;
    writer.writeRows(0, r.height, rgb.data(), 3 * sizeof(float));
  } else if (bits == 16) {
    std::vector<uint16_t> rgb(3 * texels);
    for (size_t k = 0; k < texels; ++k)
      for (int c = 0; c < 3; ++c) rgb[3 * k + c] = unorm(0.5f * r.normals[k][c] + 0.5f, 65535.0f);
    writer.writeRows(0, r.height, rgb.data(), 3 * sizeof(uint16_t));
  } else {
    std::vector<uint8_t> rgb(3 * texels);
    for (size_t k = 0; k < texels; ++k)
      for (int c = 0; c < 3; ++c) rgb[3 * k + c] = uint8_t(unorm(0.5f * r.normals[k][c] + 0.5f, 255.0f));
    writer.writeRows(0, r.height, rgb.data(), 3 * sizeof(uint8_t));
  }
}

} // namespace

uint64_t bakeBytes(int width, int height) {
  // Normals and heights (summed, then the results), sample and hit counts, the claimed, covered,
  // missed and written flags, the dilation's copy, the heights in [0, 1], the file's rows in the
  // widest encoding (float RGB) and the --gltf copy (16-bit RGB).
  const uint64_t perTexel = (12 + 4) + 2 + 4 + 1 + 4 + 12 + 6;
  return uint64_t(width) * uint64_t(height) * perTexel;
}

BakeTimes runBake(const BakeOptions& o, bool quiet) {
  BakeTimes times;
  const auto start = Clock::now();
  BakeSettings s;
  parseSize(o.size, s.width, s.height);
  checkDistinctOutputs({{"-o", o.output}, {"--height", o.heightOutput}, {"--mask", o.mask}, {"--gltf", o.gltfOutput}});
  const bool normalFloat = isFloatImageFormat(o.output);
  checkOutputPath(o.output);
  if (!o.heightOutput.empty()) checkOutputPath(o.heightOutput);
  if (!o.mask.empty()) checkOutputPath(o.mask);
  if (!o.gltfOutput.empty()) checkBakedGltfPath(o.gltfOutput);
  const uint64_t limit = decodeByteLimit(DecodeLimits{uint64_t(1) << 62, o.maxBytes});
  if (bakeBytes(s.width, s.height) > limit) {
    char why[200];
    std::snprintf(why, sizeof why, ": a bake of %dx%d texels needs %.1f GiB, more than the %.1f GiB allowed (--max-memory; "
                  "default half of this machine's memory)", s.width, s.height, double(bakeBytes(s.width, s.height)) / double(1u << 30),
                  double(limit) / double(1u << 30));
    throw InputError("--size " + o.size + why);
  }

  std::vector<std::string> lowWarnings, highWarnings, cageWarnings;
  const Scene lowScene = loadMesh(o.low, o.tangents, o.maxBytes, lowWarnings);
  const Mesh low = worldMesh(lowScene);
  if (low.indices.empty()) throw InputError(o.low + ": has no triangles to bake onto");
  if (!hasUvArea(low))
    throw InputError(o.low + ": has no texture coordinates (TEXCOORD_0 with area): a bake needs the low-poly's uv layout");
  printWarnings(lowWarnings);
  const Mesh high = worldMesh(loadMesh(o.high, o.tangents, o.maxBytes, highWarnings));
  if (high.indices.empty()) throw InputError(o.high + ": has no triangles to bake from");
  printWarnings(highWarnings, true);
  Mesh cage;
  if (!o.cage.empty()) {
    cage = worldMesh(loadMesh(o.cage, o.tangents, o.maxBytes, cageWarnings));
    printWarnings(cageWarnings, true);
    s.cage = &cage;
  }
  times.loadMs = msSince(start);

  const Bounds lowBounds = sceneBounds(lowScene);
  if (o.cageOffset && *o.cageOffset > kMaxCageReach * lowBounds.radius()) {
    char why[200];
    std::snprintf(why, sizeof why, "--cage-offset %g: at most %g here, %g times the low-poly's bounding radius (rays cast from "
                  "further lose a float's precision)", double(*o.cageOffset), double(kMaxCageReach * lowBounds.radius()),
                  double(kMaxCageReach));
    throw UsageError(why);
  }
  s.cageOffset = o.cageOffset.value_or(0.02f * lowBounds.radius());
  s.space = o.space;
  s.maxDistance = o.maxDistance;
  s.samples = o.samples;
  s.padding = o.padding;
  s.convention = o.convention;
  const bool wantHeights = !o.heightOutput.empty() || !o.gltfOutput.empty();

  const auto bakeStart = Clock::now();
  ProgressPrinter printer;
  BakeResult r;
  try {
    r = bakeMaps(low, high, s, quiet ? BakeProgress{} : BakeProgress(std::ref(printer)));
  } catch (const std::invalid_argument& e) {
    throw InputError((s.cage ? o.cage : o.low) + ": " + e.what());
  }
  times.bakeMs = msSince(bakeStart);
  times.rays = r.rays;
  times.misses = r.misses;
  if (r.overlappingSamples)
    std::fprintf(stderr, "vkdemo: warning: %s: %zu samples lie under more than one triangle (overlapping uv islands); each "
                 "took the first triangle that reached it\n", o.low.c_str(), r.overlappingSamples);

  // Heights in [0, 1] over the covered texels' range; the depth that range spans is the relief
  // depth (--height-scale) that renders it.
  const float range = r.heightMax - r.heightMin;
  times.heightScale = range;
  std::vector<float> heights;
  if (wantHeights) {
    heights.resize(r.heights.size());
    for (size_t k = 0; k < heights.size(); ++k)
      heights[k] = range > 0 ? std::clamp((r.heights[k] - r.heightMin) / range, 0.0f, 1.0f) : 1.0f;
  }

  // Every output is complete under its temporary name before the first is renamed, and all are
  // renamed together (OutputSet): a failure or a signal leaves the old set or the new, never a mix.
  const auto writeStart = Clock::now();
  OutputSet outputs;
  const OIIO::TypeDesc normalType = normalFloat ? OIIO::TypeDesc::FLOAT : o.bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
  ImageFileWriter normalWriter(o.output, s.width, s.height, 3, normalType);
  writeNormals(normalWriter, r, o.bits, normalFloat);
  outputs.add(normalWriter.finish());
  if (!o.heightOutput.empty()) {
    const bool f = isFloatImageFormat(o.heightOutput);
    ImageFileWriter heightWriter(o.heightOutput, s.width, s.height, 1, f ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT16);
    if (f) {
      heightWriter.writeRows(0, s.height, heights.data(), sizeof(float));
    } else {
      std::vector<uint16_t> h16(heights.size());
      for (size_t k = 0; k < h16.size(); ++k) h16[k] = unorm(heights[k], 65535.0f);
      heightWriter.writeRows(0, s.height, h16.data(), sizeof(uint16_t));
    }
    outputs.add(heightWriter.finish());
  }
  if (!o.mask.empty()) {
    // 255: covered and hit, 128: covered, every ray missed, 0: not covered (padding or nothing).
    std::vector<uint8_t> m(r.covered.size());
    for (size_t k = 0; k < m.size(); ++k) m[k] = !r.covered[k] ? 0 : r.missed[k] ? 128 : 255;
    ImageFileWriter maskWriter(o.mask, s.width, s.height, 1, OIIO::TypeDesc::UINT8);
    maskWriter.writeRows(0, s.height, m.data(), 1);
    outputs.add(maskWriter.finish());
  }
  if (!o.gltfOutput.empty()) writeBakedGltf(outputs, o.gltfOutput, low, r, heights, range);
  outputs.publish();
  times.writeMs = msSince(writeStart);
  times.totalMs = msSince(start);

  if (!quiet) {
    const double seconds = times.bakeMs / 1000.0;
    std::printf("baked %s onto %s: %dx%d, %s space, %d sample%s a texel, cage %s, padding %d\n", o.high.c_str(), o.low.c_str(),
                s.width, s.height, s.space == BakeSpace::Tangent ? "tangent" : "object", s.samples, s.samples == 1 ? "" : "s",
                s.cage ? ("'" + o.cage + "'").c_str() : ("offset " + std::to_string(s.cageOffset)).c_str(), s.padding);
    std::printf("texels covered %zu of %zu, rays %zu, misses %zu (%.3f%%, %zu texels), time %.2f s, %.2f Mrays/s\n",
                r.texelsCovered, size_t(s.width) * s.height, r.rays, r.misses, r.rays ? 100.0 * double(r.misses) / double(r.rays) : 0.0,
                r.missedTexels, seconds, seconds > 0 ? double(r.rays) / seconds * 1e-6 : 0.0);
    if (wantHeights)
      std::printf("heights: %g to %g along the rays from the surface; height scale %g (render with --height-scale %g)\n",
                  r.heightMin, r.heightMax, range, range);
    std::printf("time %.0f ms: load %.0f, bvh %.0f, rasterise + rays %.0f, padding %.0f, write %.0f\n", times.totalMs,
                times.loadMs, r.buildMs, r.traceMs, r.padMs, times.writeMs);
    std::printf("wrote %s", o.output.c_str());
    for (const std::string* p : {&o.heightOutput, &o.mask, &o.gltfOutput})
      if (!p->empty()) std::printf(", %s", p->c_str());
    std::printf("\n");
  }
  return times;
}

Runner addBakeCommand(CLI::App& app) {
  auto o = std::make_shared<BakeOptions>();
  CLI::App* cmd = app.add_subcommand("bake", "Bake a detailed mesh's normals (and heights) onto a simple mesh's uv layout (Embree rays)");
  cmd->footer("Rays start on the cage (the low-poly pushed out along its smoothed normals, or --cage) and go back toward\n"
              "the low-poly surface; the first hit on the detailed mesh gives its interpolated normal. Tangent space is the\n"
              "renderer's (MikkTSpace or the file's TANGENT; N, T as interpolated, B = w N x T), inverted exactly per texel.\n"
              "Example: vkdemo bake --high sculpt.glb --low game.glb -o normal.png --height height.png --gltf game_baked.glb");
  cmd->add_option("--high", o->high, "The detailed mesh (.glb, .gltf)")->required();
  cmd->add_option("--low", o->low, "The simple mesh whose uv layout receives the maps (.glb, .gltf)")->required();
  cmd->add_option("-o,--output", o->output, "Normal map to write (.png, .tif, .exr as float)")->required();
  cmd->add_option("--size", o->size, "N or WxH texels")->default_str("1024");
  std::map<std::string, BakeSpace> spaces{{"tangent", BakeSpace::Tangent}, {"object", BakeSpace::Object}};
  cmd->add_option("--space", o->space, "tangent (the low-poly's frames) or object (world space of the low-poly's file)")
      ->transform(oneOf(spaces))
      ->default_str("tangent");
  auto* offset = cmd->add_option("--cage-offset", o->cageOffset,
                                 "Cage: the low-poly pushed out by D along its smoothed normals (default 2% of its bounding "
                                 "radius, at most 100 times it)")
                     ->check(numberIn({0, 1e30, true}));
  cmd->add_option("--cage", o->cage, "Cage mesh with the low-poly's topology (triangles corner for corner)")->excludes(offset);
  cmd->add_option("--max-distance", o->maxDistance,
                  "How far a ray goes from the cage (default: twice the cage's distance from the surface)")
      ->check(numberIn({0, 1e30, true}));
  cmd->add_option("--samples", o->samples, "Samples per texel, a square grid: 1, 4, 9, 16 ... 64")
      ->check(numberIn({1, 64, false, false, true}))
      ->check(CLI::IsMember({1, 4, 9, 16, 25, 36, 49, 64}));
  cmd->add_option("--padding", o->padding, "Texels of dilation beyond the uv islands' borders")
      ->check(numberIn({0, 4096, false, false, true}))
      ->default_str("16");
  cmd->add_option("--mask", o->mask, "Coverage image: 255 covered, 128 covered but every ray missed, 0 not covered");
  std::map<std::string, Convention> conventions{{"opengl", Convention::OpenGL}, {"directx", Convention::DirectX}};
  cmd->add_option("--convention", o->convention, "opengl (+Y up the image; glTF, Blender) or directx (green flipped)")
      ->transform(oneOf(conventions))
      ->default_str("opengl");
  cmd->add_option("--bits", o->bits, "8 or 16 bits for PNG/TIFF output; .exr is 32-bit float")
      ->check(CLI::IsMember({8, 16}))
      ->default_str("16");
  std::map<std::string, TangentMethod> methods{{"mikktspace", TangentMethod::MikkTSpace}, {"average", TangentMethod::Average}};
  cmd->add_option("--tangents", o->tangents, "Frames for a low-poly without TANGENT: mikktspace or average (else the file's)")
      ->transform(oneOf(methods))
      ->default_str("mikktspace");
  cmd->add_option("--height", o->heightOutput,
                  "Height map to write: signed distance from the low-poly to the hit along the ray, in [0, 1] over its "
                  "range; the range is the --height-scale that renders it (printed, and stored by --gltf)");
  cmd->add_option("--gltf", o->gltfOutput,
                  "Write the low-poly as .glb with TANGENT, the normal map as its normalTexture and the heights "
                  "(vkdemo renders its relief modes with them)");
  addMaxMemoryOption(*cmd, o->maxBytes, "a --size whose bake, or a model whose loading,");
  return [o, cmd] {
    if (cmd->parsed()) runBake(*o);
  };
}

} // namespace vkdemo
