#include "core/image_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unistd.h>

namespace fs = std::filesystem;

namespace vkdemo {
namespace {

std::string oiioError(const std::string& fallback) {
  std::string e = OIIO::geterror();
  // OpenImageIO prefixes some messages with the file name already; keep its first line only.
  if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
  return e.empty() ? fallback : e;
}

} // namespace

HeightField readHeightField(const std::string& path, Channel channel) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a folder, not an image");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path + ": cannot read as an image (" + oiioError("unknown format") + ")");
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw InputError(path + ": image has zero size");
  if (spec.depth > 1) throw InputError(path + ": volume images are not height fields");

  HeightField field;
  field.width = spec.width;
  field.height = spec.height;
  field.sourceBits = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF ||
                             spec.format.basetype == OIIO::TypeDesc::DOUBLE
                         ? 32
                         : static_cast<int>(spec.format.size() * 8);
  field.h.resize(size_t(spec.width) * spec.height);

  const int nc = spec.nchannels;
  int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : (nc == 2 || nc == 4 ? nc - 1 : -1);
  int colour = (alpha >= 0 ? nc - 1 : nc); // channels that carry colour or grey
  int pick = -1;                            // a single channel, or -1 for luminance
  switch (channel) {
  case Channel::Luma: pick = colour >= 3 ? -1 : 0; break;
  case Channel::R: pick = 0; break;
  case Channel::G:
  case Channel::B:
    if (colour < 3) pick = 0; // a grey image's one channel is every colour channel
    else pick = channel == Channel::G ? 1 : 2;
    break;
  case Channel::A:
    if (alpha < 0) throw InputError(path + ": --channel a, but the image has no alpha channel");
    pick = alpha;
    break;
  }

  // Read in bands of rows so a large image needs only its height field plus a small buffer.
  // Tiled files (every mip-mapped EXR, many TIFFs) must be read by tiles: OpenImageIO 2.4 dies
  // with SIGFPE in read_scanlines on them. A tiled band is whole tile rows over the full width;
  // only the last one may end inside a tile row.
  const bool tiled = spec.tile_width > 0 && spec.tile_height > 0;
  int band = std::max(1, (1 << 22) / (spec.width * nc));
  if (tiled) band = std::max(1, band / spec.tile_height) * spec.tile_height;
  std::vector<float> rows(size_t(band) * spec.width * nc);
  for (int y0 = 0; y0 < spec.height; y0 += band) {
    int y1 = std::min(spec.height, y0 + band);
    bool ok = tiled ? in->read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + y0, spec.y + y1, spec.z,
                                     spec.z + std::max(1, spec.depth), 0, nc, OIIO::TypeDesc::FLOAT, rows.data())
                    : in->read_scanlines(0, 0, y0 + spec.y, y1 + spec.y, 0, 0, nc, OIIO::TypeDesc::FLOAT, rows.data());
    if (!ok) throw InputError(path + ": truncated or corrupt image data (" + oiioError("read failed") + ")");
    float* dst = field.h.data() + size_t(y0) * spec.width;
    size_t count = size_t(y1 - y0) * spec.width;
    for (size_t i = 0; i < count; ++i) {
      const float* p = &rows[i * nc];
      dst[i] = pick >= 0 ? p[pick] : 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
      // A NaN or infinite height has no gradient: it would turn its neighbours' normals into NaN,
      // which no encoding can store (the float-to-integer conversion of NaN is undefined).
      if (!std::isfinite(dst[i]))
        throw InputError(path + ": height is not a finite number at (" + std::to_string(i % spec.width) + ", " +
                         std::to_string(y0 + i / spec.width) + ")");
    }
  }
  in->close();
  return field;
}

void checkOutputPath(const std::string& path) {
  fs::path p(path);
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(path + ": folder " + dir.string() + " does not exist");
  if (p.extension().empty()) throw InputError(path + ": no file extension, so no image format (use .png, .exr, .tif ...)");
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw InputError(path + ": no image format writes '" + p.extension().string() + "' files (use .png, .exr, .tif ...)");
}

ImageFileWriter::ImageFileWriter(const std::string& path, int width, int height, int channels, OIIO::TypeDesc format)
    : path_(path), format_(format), width_(width), channels_(channels) {
  checkOutputPath(path);
  fs::path p(path);
  // Same folder (so rename is atomic), same extension (so the writer picks the same format).
  tempPath_ = (p.parent_path() / ("." + p.stem().string() + ".tmp" + std::to_string(getpid()) + p.extension().string()))
                  .string();
  out_ = OIIO::ImageOutput::create(path);
  if (!out_) throw InputError(path + ": " + oiioError("no writer for this extension"));
  OIIO::ImageSpec spec(width, height, channels, format);
  if (channels == 4) spec.alpha_channel = 3;
  // Fast zlib level: PNGs of normal maps gain little from harder compression and cost seconds.
  spec.attribute("png:compressionLevel", 1);
  spec.attribute("compression", "zip");
  if (!out_->open(tempPath_, spec)) throw InputError(path + ": cannot write (" + out_->geterror() + ")");
}

ImageFileWriter::~ImageFileWriter() {
  if (!committed_) {
    if (out_) out_->close();
    std::error_code ec;
    fs::remove(tempPath_, ec);
  }
}

void ImageFileWriter::writeRows(int y0, int y1, const void* data, size_t pixelStride) {
  if (!out_->write_scanlines(y0, y1, 0, format_, data, pixelStride))
    throw InputError(path_ + ": write failed (" + out_->geterror() + ")");
}

void ImageFileWriter::commit() {
  if (!out_->close()) throw InputError(path_ + ": write failed (" + out_->geterror() + ")");
  std::error_code ec;
  fs::rename(tempPath_, path_, ec);
  if (ec) throw InputError(path_ + ": cannot rename the finished file into place (" + ec.message() + ")");
  committed_ = true;
}

bool isFloatImageFormat(const std::string& path) {
  auto ext = fs::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm";
}

void writeRgba8(const std::string& path, int width, int height, const uint8_t* rgba, bool keepAlpha) {
  const int channels = keepAlpha ? 4 : 3;
  if (!isFloatImageFormat(path)) {
    ImageFileWriter writer(path, width, height, channels, OIIO::TypeDesc::UINT8);
    writer.writeRows(0, height, rgba, 4);
    writer.commit();
    return;
  }
  // Float formats hold linear light: undo the sRGB encoding (alpha is linear already).
  float table[256];
  for (int i = 0; i < 256; ++i) {
    float c = float(i) / 255.0f;
    table[i] = c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
  }
  std::vector<float> linear(size_t(width) * height * 4);
  for (size_t i = 0; i < linear.size(); ++i) linear[i] = i % 4 == 3 ? float(rgba[i]) / 255.0f : table[rgba[i]];
  ImageFileWriter writer(path, width, height, channels, OIIO::TypeDesc::FLOAT);
  writer.writeRows(0, height, linear.data(), 4 * sizeof(float));
  writer.commit();
}

} // namespace vkdemo
