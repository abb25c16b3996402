// Reading height images and writing images through OpenImageIO, with errors that name the file.
// Outputs are written to a temporary name beside the target and renamed on success, so a
// failure never leaves a half-written file.
#pragma once
#include "core/heightfield.h"

#include <OpenImageIO/imageio.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace vkdemo {

// "FILE: what is wrong" — the one line a user sees.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Channel { Luma, R, G, B, A };

// Any format OpenImageIO reads. Grey images are heights directly; colour images by Rec. 709
// luminance of the stored values, or one chosen channel. Keeps 16-bit and float precision.
HeightField readHeightField(const std::string& path, Channel channel = Channel::Luma);

// Checks, before any work, that `path` can be written: its folder exists and some OpenImageIO
// plugin writes its extension. Throws InputError otherwise.
void checkOutputPath(const std::string& path);

// Streams rows into `path`.tmp, renames on commit(); the destructor removes an uncommitted file.
class ImageFileWriter {
public:
  ImageFileWriter(const std::string& path, int width, int height, int channels, OIIO::TypeDesc format);
  ~ImageFileWriter();
  ImageFileWriter(const ImageFileWriter&) = delete;
  ImageFileWriter& operator=(const ImageFileWriter&) = delete;
  // Rows [y0, y1) from `data` (pixel data of `format` given at construction), `pixelStride` bytes a pixel.
  void writeRows(int y0, int y1, const void* data, size_t pixelStride);
  void commit();

private:
  std::string path_, tempPath_;
  OIIO::TypeDesc format_;
  int width_, channels_;
  std::unique_ptr<OIIO::ImageOutput> out_;
  bool committed_ = false;
};

// .exr, .hdr, .pfm: formats that store linear floating-point values.
bool isFloatImageFormat(const std::string& path);

// Whole-image convenience: RGBA8 pixels (sRGB colour) to any format, converted to linear floats
// for float formats; alpha dropped when `keepAlpha` is false.
void writeRgba8(const std::string& path, int width, int height, const uint8_t* rgba, bool keepAlpha = false);

} // namespace vkdemo
