// Reading height images and writing images through OpenImageIO, with errors that name the file.
// Inputs are checked before anything is allocated for them (DecodeLimits). Outputs go through
// OutputFile (core/io/output_file.h): every byte checked, renamed into place when complete.
#pragma once
#include "core/io/errors.h"

#include <OpenImageIO/imageio.h>

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkdemo {

// What an input may declare before anything is allocated for it: a few bytes of header can
// claim terabytes. The memory counted is the height field (4 bytes a texel) plus the decoding
// buffers (a band of rows or tiles, every channel as float).
struct DecodeLimits {
  uint64_t maxTexels = uint64_t(1) << 30; // 32768 x 32768
  uint64_t maxBytes = 0;                  // 0: half of this machine's physical memory
};
// maxBytes resolved: half of the physical memory (8 GiB where it cannot be read).
uint64_t decodeByteLimit(const DecodeLimits& limits);

// The one guard and decoding every image reader goes through (heights, normal maps,
// environments, glTF textures): `path` must be a regular file holding a 2D image that
// OpenImageIO reads (EXR headers checked, DPX refused, PNGs through vkdemo's own decoder); what
// its header declares is checked against `limits` (counting `keptBytesPerTexel` bytes a texel
// that the caller keeps, plus the decoding buffers) before anything is allocated. `start` sees
// the header and returns how many channels to decode (it may throw); `band` then gets the rows
// [y0, y1) in order, that many floats a texel. `kind` names what the caller reads ("height
// fields"), for the error on volume images. What a reader throws is an InputError naming the file.
void readImageInBands(const std::string& path, const DecodeLimits& limits, uint64_t keptBytesPerTexel,
                      const std::string& kind, const std::function<int(const OIIO::ImageSpec&)>& start,
                      const std::function<void(int y0, int y1, const float* rows)>& band);
// The same for an image in memory (a glTF's), named `name` in messages: PNG, JPEG or WebP only.
void readImageInBands(const std::string& name, const std::vector<uint8_t>& bytes, const DecodeLimits& limits,
                      uint64_t keptBytesPerTexel, const std::string& kind,
                      const std::function<int(const OIIO::ImageSpec&)>& start,
                      const std::function<void(int y0, int y1, const float* rows)>& band);

// Runs `read` with stderr held: what a library prints there meanwhile (libpng's "libpng error:
// ...") is folded into an InputError's one line, printed unchanged if `read` succeeds, and
// copied to the real stderr should the process die first (a crash report is never swallowed).
void runFoldingLibraryStderr(const std::function<void()>& read);
template <class Read> auto foldingLibraryStderr(Read read) -> decltype(read()) {
  std::optional<decltype(read())> result;
  runFoldingLibraryStderr([&] { result.emplace(read()); });
  return std::move(*result);
}

// Runs `read`, calls into OpenImageIO's readers, and turns what one of them throws on a damaged
// file (its GIF reader throws std::length_error for a canvas it cannot size; found by the fuzzer)
// into an InputError naming `path`. An InputError passes unchanged.
template <class Read> auto guardedRead(const std::string& path, Read read) -> decltype(read()) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": damaged or unreadable image (its reader failed: " + e.what() + ")");
  }
}

// Checks, before any work, that `path` can be written: its folder exists and an OpenImageIO
// plugin that writes through vkdemo's checked file writes its extension. Throws InputError otherwise.
void checkOutputPath(const std::string& path);

class OutputFile;
class CheckedProxy;
class PngEncoder;

// Streams rows into a temporary file (OutputFile), renamed into place by commit(); a failure
// at any step, or destruction before commit(), leaves no file and the target untouched.
// finish() instead hands over the complete file, for an OutputSet to publish with others.
// PNG goes through PngEncoder (faster than libpng, smaller files: png_encoder.h says how); every
// other format through OpenImageIO.
class ImageFileWriter {
public:
  ImageFileWriter(const std::string& path, int width, int height, int channels, OIIO::TypeDesc format);
  ~ImageFileWriter();
  ImageFileWriter(const ImageFileWriter&) = delete;
  ImageFileWriter& operator=(const ImageFileWriter&) = delete;
  // Rows [y0, y1) from `data` (pixel data of `format` given at construction), `pixelStride` bytes a pixel.
  void writeRows(int y0, int y1, const void* data, size_t pixelStride);
  // Encodes what is left, flushes and closes (OutputFile::finish): every failure is reported
  // here. The writer is spent afterwards.
  std::unique_ptr<OutputFile> finish();
  // finish(), then renamed into place.
  void commit();

private:
  [[noreturn]] void fail(const std::string& oiioMessage);
  std::string path_;
  OIIO::TypeDesc format_;
  // Destroyed in reverse: the writer closes through the proxy before the file goes.
  std::unique_ptr<OutputFile> file_;
  std::unique_ptr<CheckedProxy> proxy_;
  std::unique_ptr<OIIO::ImageOutput> out_;
  std::unique_ptr<PngEncoder> png_; // 8- and 16-bit PNG: vkdemo's own parallel encoder, not out_
};

// .exr, .hdr, .pfm: formats that store linear floating-point values.
bool isFloatImageFormat(const std::string& path);

// Whole-image convenience: RGBA8 pixels (sRGB colour) to any format, converted to linear floats
// for float formats; alpha dropped when `keepAlpha` is false. Returns the finished file
// (ImageFileWriter::finish): commit() it, or add it to an OutputSet.
std::unique_ptr<OutputFile> encodeRgba8(const std::string& path, int width, int height, const uint8_t* rgba,
                                        bool keepAlpha = false);

} // namespace vkdemo
