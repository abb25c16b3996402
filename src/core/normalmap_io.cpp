#include "core/normalmap_io.h"

#include "core/image_io.h"

#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;

namespace vkdemo {

GradientField readNormalMapGradients(const std::string& path, float strength, Convention convention) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a folder, not an image");
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string e = OIIO::geterror();
    if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
    throw InputError(path + ": cannot read as an image (" + (e.empty() ? "unknown format" : e) + ")");
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) throw InputError(path + ": image has zero size");
  if (spec.depth > 1) throw InputError(path + ": volume images are not normal maps");
  if (spec.nchannels < 3)
    throw InputError(path + ": " + std::to_string(spec.nchannels) + " channel" + (spec.nchannels == 1 ? "" : "s") +
                     ", but a normal map has 3 (RGB); is it a height image?");

  const int w = spec.width, h = spec.height;
  GradientField g{w, h, std::vector<float>(size_t(w) * h), std::vector<float>(size_t(w) * h)};
  const float greenSign = convention == Convention::DirectX ? -1.0f : 1.0f;
  // Per row: texels far from unit length, and the first of them (−1: none); also the first
  // non-finite one. Rows are decoded in parallel, so each keeps its own.
  std::vector<int> offCount(h, 0), firstOff(h, -1), firstNonFinite(h, -1);
  std::vector<float> firstOffLength(h, 0.0f);

  // Bands of rows, as readHeightField reads them: tiled files by whole tile rows (OpenImageIO 2.4
  // dies with SIGFPE in read_scanlines on tiled files).
  const bool tiled = spec.tile_width > 0 && spec.tile_height > 0;
  int band = std::max(1, (1 << 22) / (w * 3));
  if (tiled) band = std::max(1, band / spec.tile_height) * spec.tile_height;
  std::vector<float> rows(size_t(band) * w * 3);
  for (int y0 = 0; y0 < h; y0 += band) {
    int y1 = std::min(h, y0 + band);
    bool ok = tiled ? in->read_tiles(0, 0, spec.x, spec.x + w, spec.y + y0, spec.y + y1, spec.z,
                                     spec.z + std::max(1, spec.depth), 0, 3, OIIO::TypeDesc::FLOAT, rows.data())
                    : in->read_scanlines(0, 0, y0 + spec.y, y1 + spec.y, 0, 0, 3, OIIO::TypeDesc::FLOAT, rows.data());
    if (!ok) {
      std::string e = in->geterror();
      if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
      throw InputError(path + ": truncated or corrupt image data (" + (e.empty() ? "read failed" : e) + ")");
    }
    tbb::parallel_for(y0, y1, [&](int y) {
      const float* c = rows.data() + size_t(y - y0) * w * 3;
      for (int x = 0; x < w; ++x, c += 3) {
        size_t i = size_t(y) * w + x;
        if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
          if (firstNonFinite[y] < 0) firstNonFinite[y] = x;
          g.gx[i] = g.gy[i] = 0;
          continue;
        }
        float nx = 2.0f * c[0] - 1.0f, ny = 2.0f * c[1] - 1.0f, nz = 2.0f * c[2] - 1.0f;
        float length = std::sqrt(nx * nx + ny * ny + nz * nz);
        if (std::abs(length - 1.0f) > kNormalLengthTolerance) {
          if (offCount[y]++ == 0) firstOff[y] = x, firstOffLength[y] = length;
        }
        if (length > 0) nx /= length, ny /= length, nz /= length;
        else nz = 1;
        normalToGradient(nx, greenSign * ny, nz, strength, g.gx[i], g.gy[i]);
      }
    });
    for (int y = y0; y < y1; ++y)
      if (firstNonFinite[y] >= 0)
        throw InputError(path + ": value is not a finite number at (" + std::to_string(firstNonFinite[y]) + ", " +
                         std::to_string(y) + ")");
  }
  in->close();

  size_t off = 0;
  int offRow = -1;
  for (int y = 0; y < h; ++y) {
    off += size_t(offCount[y]);
    if (offRow < 0 && offCount[y] > 0) offRow = y;
  }
  if (double(off) > kMaxOffUnitFraction * double(w) * double(h)) {
    char detail[160];
    std::snprintf(detail, sizeof detail,
                  "not a normal map: %.1f%% of texels decode to vectors far from unit length (|2c - 1| = %.2f at "
                  "(%d, %d)); normal maps store c = 0.5 n + 0.5 with |n| = 1",
                  100.0 * double(off) / (double(w) * h), firstOffLength[offRow], firstOff[offRow], offRow);
    throw InputError(path + ": " + detail);
  }
  return g;
}

} // namespace vkdemo
