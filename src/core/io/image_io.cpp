#include "core/io/image_io.h"

#include "core/io/huge_pages.h"
#include "core/io/input_file.h"
#include "core/io/output_file.h"
#include "core/io/png_decoder.h"
#include "core/io/png_encoder.h"
#include "core/io/scope_exit.h"

#include <OpenImageIO/filesystem.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <future>
#include <sys/stat.h>
#include <sys/wait.h>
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

std::string bytesText(uint64_t bytes) {
  char text[32];
  if (bytes >= (uint64_t(1) << 30)) std::snprintf(text, sizeof text, "%.1f GiB", double(bytes) / double(1u << 30));
  else if (bytes >= (uint64_t(1) << 20)) std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / double(1u << 20));
  else if (bytes >= 1024) std::snprintf(text, sizeof text, "%.1f KiB", double(bytes) / 1024.0);
  else std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
  return text;
}

// OpenEXR 3.1 allocates (and clears) whatever size an attribute in the header claims before
// reading it: ten bytes can ask for 2 GB. Each attribute's size is checked here against the
// bytes the file has. `f` stands after the 8 bytes of magic number and version.
void checkExrHeader(std::ifstream& f, uint64_t fileSize, const std::string& path) {
  auto fail = [&](const std::string& what) { throw InputError(path + ": not a valid OpenEXR file (" + what + ")"); };
  f.seekg(4);
  uint32_t version = 0;
  if (!f.read(reinterpret_cast<char*>(&version), 4)) fail("no version field");
  const bool multipart = version & 0x1000;
  auto readName = [&](std::string& out) {
    out.clear();
    for (char c; f.get(c);) {
      if (c == '\0') return true;
      if (out.size() == 255) fail("a name longer than 255 bytes in its header");
      out += c;
    }
    fail("its header ends early");
    return false;
  };
  for (int header = 0;; ++header) {
    std::string name, type;
    int attributes = 0;
    for (;; ++attributes) {
      readName(name);
      if (name.empty()) break; // the end of this header
      readName(type);
      int32_t size = 0;
      if (!f.read(reinterpret_cast<char*>(&size), 4)) fail("its header ends early");
      const uint64_t at = uint64_t(f.tellg());
      if (size < 0 || uint64_t(size) > fileSize - at)
        fail("attribute '" + name + "' claims " + std::to_string(size) + " bytes, and the file has " +
             std::to_string(fileSize - at) + " left");
      f.seekg(std::streamoff(size), std::ios::cur);
    }
    // A single-part file has one header; a multi-part file ends its list with an empty one.
    if (!multipart || attributes == 0 || header > 10000) break;
  }
}

// a * b, or false where it does not fit in 64 bits.
bool multiply(uint64_t a, uint64_t b, uint64_t& product) { return !__builtin_mul_overflow(a, b, &product); }

} // namespace

// An OpenImageIO file handle that writes into an OutputFile. It reports every write as done:
// the OutputFile keeps the first OS error, and the writer's own reaction to a failed write
// (PNG and BMP carry on and close "successfully", libjpeg calls exit()) never comes into play.
class CheckedProxy : public OIIO::Filesystem::IOProxy {
public:
  explicit CheckedProxy(OutputFile& file) : IOProxy(file.temporaryPath(), Write), file_(file) {}
  const char* proxytype() const override { return "vkdemo-checked"; }
  size_t write(const void* data, size_t size) override {
    file_.pwrite(data, size, m_pos);
    m_pos += int64_t(size);
    return size;
  }
  size_t pwrite(const void* data, size_t size, int64_t offset) override { return file_.pwrite(data, size, offset); }
  size_t read(void* data, size_t size) override {
    size_t n = file_.pread(data, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pread(void* data, size_t size, int64_t offset) override { return file_.pread(data, size, offset); }
  size_t size() const override { return size_t(file_.size()); }

private:
  OutputFile& file_;
};

namespace {

// Holds stderr in a temporary file while a library that prints its own messages decodes. A
// forked watchdog keeps the real stderr and waits for a word from us: should we die first
// (abort, sanitizer report, signal), its end of the pipe closes without one and it copies what
// was held to the real stderr, so a crash report is never swallowed.
class StderrHold {
public:
  StderrHold() {
    std::fflush(stderr);
    capture_ = std::tmpfile();
    if (!capture_) return;
    int pipeFds[2];
    saved_ = ::dup(STDERR_FILENO);
    if (saved_ < 0 || ::pipe(pipeFds) != 0) {
      abandon();
      return;
    }
    pid_t pid = ::fork();
    if (pid < 0) {
      ::close(pipeFds[0]);
      ::close(pipeFds[1]);
      abandon();
      return;
    }
    if (pid == 0) watch(pipeFds[0], pipeFds[1]);
    ::close(pipeFds[0]);
    word_ = pipeFds[1];
    watchdog_ = pid;
    ::dup2(::fileno(capture_), STDERR_FILENO);
  }
  ~StderrHold() { release(); }
  bool holding() const { return watchdog_ > 0; }

  // Gives stderr back and returns what was held, as one line.
  std::string release() {
    if (!holding()) return {};
    std::fflush(stderr);
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
    (void)!::write(word_, "k", 1);
    ::close(word_);
    ::waitpid(watchdog_, nullptr, 0);
    watchdog_ = -1;
    std::string text;
    std::rewind(capture_);
    for (int c; (c = std::fgetc(capture_)) != EOF;) text += c == '\n' ? ' ' : char(c);
    std::fclose(capture_);
    capture_ = nullptr;
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text;
  }

private:
  void abandon() {
    if (saved_ >= 0) ::close(saved_);
    std::fclose(capture_);
    capture_ = nullptr;
  }
  // The watchdog: async-signal-safe calls only (we forked a process that may have threads).
  [[noreturn]] void watch(int in, int out) {
    ::close(out);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::signal(sig, SIG_IGN); // outlive a Ctrl-C to the group
    char word;
    ssize_t n;
    while ((n = ::read(in, &word, 1)) < 0 && errno == EINTR) {
    }
    if (n != 1) {
      char buffer[4096];
      off_t at = 0;
      for (ssize_t got; (got = ::pread(::fileno(capture_), buffer, sizeof buffer, at)) > 0; at += got)
        (void)!::write(saved_, buffer, size_t(got));
    }
    ::_exit(0);
  }
  FILE* capture_ = nullptr;
  int saved_ = -1, word_ = -1;
  pid_t watchdog_ = -1;
};

} // namespace

uint64_t decodeByteLimit(const DecodeLimits& limits) {
  if (limits.maxBytes) return limits.maxBytes;
  long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || pageSize <= 0) return uint64_t(8) << 30;
  return uint64_t(pages) * uint64_t(pageSize) / 2;
}

namespace {

// An image opened by the one guard every reader goes through: a PNG vkdemo's decoder takes, or
// an OpenImageIO reader (from the file, or from memory through `memory`).
struct OpenedImage {
  std::unique_ptr<PngDecoder> png;
  std::unique_ptr<OIIO::Filesystem::IOMemReader> memory;
  std::unique_ptr<OIIO::ImageInput> in;
};

OpenedImage openImageFile(const std::string& path) {
  // Only a regular file has an end: /dev/zero or a pipe would keep a format probe reading forever.
  const uint64_t size = requireRegularFile(path);
  OpenedImage image;
  if (size >= 8) {
    std::ifstream f(path, std::ios::binary);
    char magic[8] = {};
    if (f.read(magic, 8) && std::memcmp(magic, "\x76\x2f\x31\x01", 4) == 0) checkExrHeader(f, size, path);
    // OpenImageIO 2.4's DPX reader allocates what the header claims (2.8 GB for a fuzzed file)
    // inside open(), before any size can be checked: DPX is refused.
    if (std::memcmp(magic, "SDPX", 4) == 0 || std::memcmp(magic, "XPDS", 4) == 0)
      throw InputError(path + ": DPX files are not read (convert to PNG, TIFF or EXR)");
    if (std::memcmp(magic, "\x89PNG\r\n\x1a\n", 8) == 0 && size < (uint64_t(1) << 31)) {
      std::vector<uint8_t> bytes = largeVector<uint8_t>(static_cast<size_t>(size));
      std::memcpy(bytes.data(), magic, 8);
      if (!f.read(reinterpret_cast<char*>(bytes.data()) + 8, std::streamsize(bytes.size() - 8)))
        throw InputError(path + ": cannot read (" + std::strerror(errno) + ")");
      image.png = PngDecoder::open(std::move(bytes));
    }
  }
  if (!image.png) {
    image.in = guardedRead(path, [&] { return OIIO::ImageInput::open(path); });
    if (!image.in) throw InputError(path + ": cannot read as an image (" + oiioError("unknown format") + ")");
  }
  return image;
}

// glTF allows PNG and JPEG (and WebP by extension); nothing else reaches a reader from memory.
OpenedImage openImageBytes(const std::string& name, const std::vector<uint8_t>& bytes) {
  const uint8_t* b = bytes.data();
  const size_t n = bytes.size();
  const char* ext = n >= 8 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0                              ? "png"
                    : n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF                              ? "jpg"
                    : n >= 12 && std::memcmp(b, "RIFF", 4) == 0 && std::memcmp(b + 8, "WEBP", 4) == 0 ? "webp"
                                                                                                         : nullptr;
  if (!ext) throw InputError(name + ": not a PNG, JPEG or WebP image");
  OpenedImage image;
  if (std::strcmp(ext, "png") == 0) image.png = PngDecoder::open(bytes);
  if (!image.png) {
    // The format's own reader, given the bytes: ImageInput::open would, on a damaged image, try
    // every other format by the name, and some open the name as a file (found by the fuzzer:
    // a memory.png in the working folder was opened).
    // Created by the format's name alone: given a file name, create() checks it with the
    // format's valid_file(), which opens that name.
    image.memory = std::make_unique<OIIO::Filesystem::IOMemReader>(const_cast<uint8_t*>(b), n);
    const std::string fakeName = ext;
    image.in = guardedRead(name, [&] { return OIIO::ImageInput::create(fakeName, false, nullptr, image.memory.get()); });
    if (!image.in || !image.in->supports("ioproxy") || !image.in->set_ioproxy(image.memory.get()))
      throw InputError(name + ": cannot decode " + ext + " from memory (" + oiioError("no reader") + ")");
    OIIO::ImageSpec spec;
    if (!guardedRead(name, [&] { return image.in->open(fakeName, spec); }))
      throw InputError(name + ": cannot decode (" + oiioError(image.in->geterror()) + ")");
  }
  return image;
}

void readOpenedInBands(const std::string& path, OpenedImage& opened, const DecodeLimits& limits, uint64_t keptBytesPerTexel,
                       const std::string& kind, const std::function<int(const OIIO::ImageSpec&)>& start,
                       const std::function<void(int, int, const float*)>& band) {
  std::unique_ptr<PngDecoder>& png = opened.png;
  std::unique_ptr<OIIO::ImageInput>& in = opened.in;
  OIIO::ImageSpec pngSpec;
  if (png) {
    pngSpec = OIIO::ImageSpec(png->width(), png->height(), png->channels(),
                              png->bits() == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16);
    if (png->channels() == 2 || png->channels() == 4) pngSpec.alpha_channel = png->channels() - 1;
  }
  const OIIO::ImageSpec& spec = png ? pngSpec : in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw InputError(path + ": image has zero size");
  if (spec.depth > 1) throw InputError(path + ": volume images are not " + kind);

  // What the header declares, checked in 64 bits before anything is allocated for it.
  const uint64_t width = uint64_t(spec.width), height = uint64_t(spec.height);
  const uint64_t texels = width * height; // both below 2^31
  const std::string declared = std::to_string(spec.width) + "x" + std::to_string(spec.height);
  if (texels > limits.maxTexels)
    throw InputError(path + ": declares " + declared + " = " + std::to_string(texels) + " texels, more than the limit of " +
                     std::to_string(limits.maxTexels) + " (raise it with --max-texels)");
  const int channels = start(spec);
  const uint64_t nc = uint64_t(channels);
  // Read in bands of rows so a large image needs only what the caller keeps plus a small buffer.
  // Tiled files (every mip-mapped EXR, many TIFFs) must be read by tiles: OpenImageIO 2.4 dies
  // with SIGFPE in read_scanlines on them. A tiled band is whole tile rows over the full width;
  // only the last one may end inside a tile row.
  const bool tiled = spec.tile_width > 0 && spec.tile_height > 0;
  const uint64_t rowFloats = width * nc; // below 2^62
  uint64_t rows = std::max<uint64_t>(1, (uint64_t(1) << 22) / rowFloats);
  if (tiled) rows = std::max<uint64_t>(1, rows / uint64_t(spec.tile_height)) * uint64_t(spec.tile_height);
  rows = std::min(rows, height);
  uint64_t bandBytes = 0, tileBytes = 0, bytes = 0;
  bool fits = multiply(rows * 4, rowFloats, bandBytes) && multiply(texels, keptBytesPerTexel, bytes) &&
              !__builtin_add_overflow(bytes, bandBytes, &bytes);
  if (fits && tiled) // the reader holds at least a tile of every channel
    fits = multiply(uint64_t(spec.tile_width) * uint64_t(spec.tile_height), uint64_t(spec.nchannels) * 4, tileBytes) &&
           !__builtin_add_overflow(bytes, tileBytes, &bytes);
  const uint64_t byteLimit = decodeByteLimit(limits);
  if (!fits || bytes > byteLimit)
    throw InputError(path + ": declares " + declared + " texels of " + std::to_string(spec.nchannels) +
                     " channel(s): decoding needs " + (fits ? bytesText(bytes) : std::string("more than 2^64 bytes")) +
                     ", more than the limit of " + bytesText(byteLimit) +
                     (limits.maxBytes ? "" : ", half of this machine's memory") + " (raise it with --max-memory)");
  // OpenImageIO's scanline readers convert through a buffer of their own of at least its
  // "read_chunk" rows (or a TIFF's strip), whatever band is asked for: a 65536-texel row of 256
  // channels made it ask for 4 GiB (found by the fuzzer).
  if (!tiled && !png) {
    int readChunk = 256;
    OIIO::getattribute("read_chunk", readChunk);
    const uint64_t chunkRows = uint64_t(std::max({1, readChunk, spec.get_int_attribute("tiff:RowsPerStrip", 0)}));
    const uint64_t rowBytes = uint64_t(spec.scanline_bytes(true));
    uint64_t chunkBytes = 0;
    if (!multiply(chunkRows, rowBytes, chunkBytes) || chunkBytes > byteLimit)
      throw InputError(path + ": declares " + declared + " texels of " + std::to_string(spec.nchannels) +
                       " channel(s): its reader decodes " + std::to_string(chunkRows) + " rows of " + bytesText(rowBytes) +
                       " at once, more than the limit of " + bytesText(byteLimit) +
                       (limits.maxBytes ? "" : ", half of this machine's memory") + " (raise it with --max-memory)");
  }

  std::vector<float> buffer(rows * rowFloats);
  if (png) {
    // Two bands in flight: this thread decodes the next band (inflating is serial) while the
    // caller's work on the one before runs on another; the caller's calls stay in order, one at
    // a time. A failure on either side waits for the other before the buffers go.
    std::vector<float> second(rows * rowFloats);
    float* buffers[2] = {buffer.data(), second.data()};
    std::future<void> previous;
    ScopeExit settle([&] {
      if (previous.valid()) previous.wait();
    });
    int k = 0;
    for (int y0 = 0; y0 < spec.height; y0 += int(rows), ++k) {
      const int y1 = int(std::min<uint64_t>(height, uint64_t(y0) + rows));
      float* rowsOut = buffers[k & 1];
      try {
        png->read(y1 - y0, channels, rowsOut);
      } catch (const std::runtime_error& e) {
        if (previous.valid()) previous.get(); // an error in an earlier band is the one to report
        throw InputError(path + ": truncated or corrupt image data (" + e.what() + ")");
      }
      if (previous.valid()) previous.get();
      previous = std::async(std::launch::async, [&band, y0, y1, rowsOut] { band(y0, y1, rowsOut); });
    }
    previous.get();
    return;
  }
  for (int y0 = 0; y0 < spec.height; y0 += int(rows)) {
    int y1 = int(std::min<uint64_t>(height, uint64_t(y0) + rows));
    bool ok = guardedRead(path, [&] {
      return tiled ? in->read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + y0, spec.y + y1, spec.z,
                                    spec.z + std::max(1, spec.depth), 0, channels, OIIO::TypeDesc::FLOAT, buffer.data())
                   : in->read_scanlines(0, 0, y0 + spec.y, y1 + spec.y, 0, 0, channels, OIIO::TypeDesc::FLOAT,
                                        buffer.data());
    });
    if (!ok) throw InputError(path + ": truncated or corrupt image data (" + oiioError("read failed") + ")");
    band(y0, y1, buffer.data());
  }
  if (in) in->close();
}

} // namespace

void readImageInBands(const std::string& path, const DecodeLimits& limits, uint64_t keptBytesPerTexel,
                      const std::string& kind, const std::function<int(const OIIO::ImageSpec&)>& start,
                      const std::function<void(int, int, const float*)>& band) {
  OpenedImage image = openImageFile(path);
  readOpenedInBands(path, image, limits, keptBytesPerTexel, kind, start, band);
}

void readImageInBands(const std::string& name, const std::vector<uint8_t>& bytes, const DecodeLimits& limits,
                      uint64_t keptBytesPerTexel, const std::string& kind,
                      const std::function<int(const OIIO::ImageSpec&)>& start,
                      const std::function<void(int, int, const float*)>& band) {
  OpenedImage image = openImageBytes(name, bytes);
  readOpenedInBands(name, image, limits, keptBytesPerTexel, kind, start, band);
}

void runFoldingLibraryStderr(const std::function<void()>& read) {
  StderrHold hold;
  if (!hold.holding()) return read();
  try {
    read();
    if (std::string text = hold.release(); !text.empty()) std::fprintf(stderr, "%s\n", text.c_str());
  } catch (const InputError& e) {
    std::string text = hold.release();
    throw InputError(text.empty() ? std::string(e.what()) : std::string(e.what()) + ": " + text);
  }
}

void checkOutputPath(const std::string& path) {
  fs::path p(path);
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(path + ": folder " + dir.string() + " does not exist");
  if (p.extension().empty()) throw InputError(path + ": no file extension, so no image format (use .png, .exr, .tif ...)");
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw InputError(path + ": no image format writes '" + p.extension().string() + "' files (use .png, .exr, .tif ...)");
  // A writer that opens the file itself (SGI, FITS, HEIF, ...) would keep its write errors to itself.
  // OpenImageIO 2.4's IFF writer claims IOProxy support but sends only its header through one.
  if (!out->supports("ioproxy") || std::string(out->format_name()) == "iff")
    throw InputError(path + ": vkdemo cannot check writes of " + out->format_name() + " files (use .png, .exr, .tif ...)");
}

ImageFileWriter::ImageFileWriter(const std::string& path, int width, int height, int channels, OIIO::TypeDesc format)
    : path_(path), format_(format) {
  checkOutputPath(path);
  std::string ext = fs::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png" && (format == OIIO::TypeDesc::UINT8 || format == OIIO::TypeDesc::UINT16)) {
    png_ = std::make_unique<PngEncoder>(width, height, channels, format == OIIO::TypeDesc::UINT8 ? 8 : 16);
    file_ = std::make_unique<OutputFile>(path);
    return;
  }
  out_ = OIIO::ImageOutput::create(path);
  if (!out_) throw InputError(path + ": " + oiioError("no writer for this extension"));
  // Members built so far are destroyed if anything below throws: no temporary file outlives it.
  file_ = std::make_unique<OutputFile>(path);
  proxy_ = std::make_unique<CheckedProxy>(*file_);
  OIIO::ImageSpec spec(width, height, channels, format);
  if (channels == 4) spec.alpha_channel = 3;
  // Fast zlib level: PNGs of normal maps gain little from harder compression and cost seconds.
  spec.attribute("png:compressionLevel", 1);
  spec.attribute("compression", "zip");
  if (!out_->set_ioproxy(proxy_.get()) || !out_->open(file_->temporaryPath(), spec)) fail(out_->geterror());
}

ImageFileWriter::~ImageFileWriter() {
  // Uncommitted: the writer finishes into the proxy, then the OutputFile removes the file.
  png_.reset();
  if (out_) out_->close();
  out_.reset();
}

void ImageFileWriter::fail(const std::string& oiioMessage) {
  // The OS error, when there was one, is the cause; the writer's words are its consequence.
  if (file_ && file_->failed()) throw InputError(file_->errorMessage());
  throw InputError(path_ + ": cannot write (" + (oiioMessage.empty() ? std::string("unknown error") : oiioMessage) + ")");
}

void ImageFileWriter::writeRows(int y0, int y1, const void* data, size_t pixelStride) {
  if (png_) return png_->addRows(y0, y1, data, pixelStride);
  if (!out_->write_scanlines(y0, y1, 0, format_, data, pixelStride) || file_->failed()) fail(out_->geterror());
}

std::unique_ptr<OutputFile> ImageFileWriter::finish() {
  if (png_) {
    png_->finish(*file_);
    png_.reset();
  } else {
    bool closed = out_->close();
    std::string message = out_->geterror();
    out_.reset();
    proxy_.reset();
    if (!closed || file_->failed()) fail(message);
  }
  file_->finish();
  return std::move(file_);
}

void ImageFileWriter::commit() { finish()->commit(); }

bool isFloatImageFormat(const std::string& path) {
  auto ext = fs::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm";
}

std::unique_ptr<OutputFile> encodeRgba8(const std::string& path, int width, int height, const uint8_t* rgba,
                                        bool keepAlpha) {
  const int channels = keepAlpha ? 4 : 3;
  if (!isFloatImageFormat(path)) {
    ImageFileWriter writer(path, width, height, channels, OIIO::TypeDesc::UINT8);
    writer.writeRows(0, height, rgba, 4);
    return writer.finish();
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
  return writer.finish();
}

} // namespace vkdemo
