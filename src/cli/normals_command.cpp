#include "cli/normals_command.h"

#include "cli/commands.h"
#include "cli/option_checks.h"
#include "core/io/scope_exit.h"
#include "core/maps/filter_choice.h"
#include "gpu/passes/normalmap_pass.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <unistd.h>

namespace vkdemo {
namespace {

using Clock = std::chrono::steady_clock;
double msBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::string formatMs(double ms, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, ms);
  return text;
}

} // namespace

NormalsTimes runNormals(const NormalsOptions& o, bool quiet) {
  NormalsTimes times;
  auto start = Clock::now();
  checkOutputPath(o.output); // fail before any work
  HeightField field = readHeightFieldOneLine(o.input, o.channel, o.limits);
  auto decoded = Clock::now();
  times.decodeMs = msBetween(start, decoded);

  NormalMapSettings settings;
  settings.strength = o.strength.value_or(kDefaultStrength);
  // No --filter (or --filter auto): the filter the data calls for (core/maps/filter_choice.h).
  if (o.filter) {
    settings.filter = *o.filter;
  } else {
    auto t0 = Clock::now();
    settings.filter = chooseFilter(field, settings.strength, o.wrap).filter;
    times.chooseMs = msBetween(t0, Clock::now());
  }
  settings.wrap = o.wrap;
  settings.convention = o.convention;
  if (auto texel = firstUnrepresentableNormal(field, settings)) {
    char why[160];
    std::snprintf(why, sizeof why, ": the height step at texel (%d, %d) is too steep for strength %g: its normal "
                  "overflows float arithmetic (scale the heights into [0, 1])", texel->x, texel->y, settings.strength);
    throw InputError(o.input + why);
  }

  Encoding encoding = Encoding::Unorm8;
  OIIO::TypeDesc fileType = OIIO::TypeDesc::UINT8;
  if (isFloatImageFormat(o.output)) {
    encoding = Encoding::Float32;
    fileType = OIIO::TypeDesc::FLOAT;
  } else if (o.bits.value_or(field.sourceBits > 8 ? 16 : 8) == 16) {
    encoding = Encoding::Unorm16;
    fileType = OIIO::TypeDesc::UINT16;
  }

  // Opened with the first band: libpng prints "No IDATs written" when a PNG opened but never
  // written is abandoned, a second stderr line after an error in setting up the GPU work.
  std::optional<ImageFileWriter> writer;
  const size_t stride = bytesPerTexel(encoding);
  // Bands are written as they come; the alpha of the RGBA texels is skipped by the stride.
  // Progress on a terminal for jobs that take seconds (tens of megatexels), never in logs or pipes.
  const bool progress = !quiet && isatty(STDERR_FILENO) && size_t(field.width) * field.height >= (size_t(1) << 24);
  auto sink = [&](int row0, int row1, const void* texels) {
    auto t0 = Clock::now();
    if (!writer) writer.emplace(o.output, field.width, field.height, 3, fileType);
    writer->writeRows(row0, row1, texels, stride);
    times.encodeMs += msBetween(t0, Clock::now());
    if (progress) std::fprintf(stderr, "\rnormals: %3d%% (%d of %d rows)", int(100.0 * row1 / field.height), row1, field.height);
  };

  auto computeStart = Clock::now();
  if (o.cpu) {
    const int band = 256;
    std::vector<uint8_t> texels(size_t(band) * field.width * stride);
    for (int row0 = 0; row0 < field.height; row0 += band) {
      int row1 = std::min(field.height, row0 + band);
      auto t0 = Clock::now();
      normalMapCpu(field, settings, encoding, texels.data(), row0, row1);
      times.kernelMs += msBetween(t0, Clock::now());
      sink(row0, row1, texels.data());
      times.bands++;
    }
  } else {
    GpuSession session(o.device, false);
    {
      NormalMapPass pass;
      ScopeExit releasePass([&] { destroyNormalMapPass(session.ctx(), pass); });
      createNormalMapPass(session.ctx(), pass);
      try {
        auto stats = computeNormalMapGpu(session.ctx(), pass, field, settings, encoding, sink);
        times.kernelMs = stats.kernelMs;
        times.uploadMs = stats.uploadMs;
        times.downloadMs = stats.invalidateMs;
        times.bands = stats.bands;
      } catch (const InputError& e) { // what the image asks of the device, about the image
        throw InputError(o.input + ": " + e.what());
      }
    }
    session.finish();
  }
  times.computeWallMs = msBetween(computeStart, Clock::now()) - times.encodeMs;
  if (progress) std::fprintf(stderr, "\n");
  auto t0 = Clock::now();
  writer->commit();
  times.encodeMs += msBetween(t0, Clock::now());
  times.totalMs = msBetween(start, Clock::now());

  if (!quiet) {
    const char* bitsText = encoding == Encoding::Float32 ? "float" : encoding == Encoding::Unorm16 ? "16-bit" : "8-bit";
    std::printf("wrote %s (%dx%d, %s, filter %s%s, strength %g, wrap %s%s) on %s\n", o.output.c_str(), field.width,
                field.height, bitsText, toString(settings.filter), o.filter ? "" : " (auto)", settings.strength,
                toString(settings.wrap),
                settings.convention == Convention::DirectX ? ", DirectX green" : "", o.cpu ? "the CPU" : "the GPU");
    // The GPU writes each band into host-mapped memory that the encoder reads in place: the only
    // download work of its own is invalidating that memory where it is not host-coherent.
    std::string upload = o.cpu ? "none" : formatMs(times.uploadMs, 1);
    std::string download = o.cpu ? "none"
                           : times.downloadMs ? formatMs(*times.downloadMs, 1) + " (invalidate; read in place by the encoder)"
                                              : "in place (coherent mapped memory, read by the encoder)";
    std::printf("time %.1f ms: decode %.1f, choose filter %.1f, upload %s, %s %.2f, compute wall %.1f, download %s, "
                "encode %.1f (%d band%s)\n",
                times.totalMs, times.decodeMs, times.chooseMs, upload.c_str(), o.cpu ? "cpu kernel" : "gpu kernel", times.kernelMs,
                times.computeWallMs, download.c_str(), times.encodeMs, times.bands, times.bands == 1 ? "" : "s");
  }
  return times;
}

Runner addNormalsCommand(CLI::App& app) {
  auto o = std::make_shared<NormalsOptions>();
  CLI::App* cmd = app.add_subcommand("normals", "Make a tangent-space normal map from a height image (compute shader)");
  cmd->footer(
      "Heights: a grey image is read as h in [0,1] directly; a colour image by Rec. 709 luminance of its stored\n"
      "values (or --channel). 16-bit and float images keep their precision throughout.\n"
      "Output: linear RGB, c = 0.5 n + 0.5, OpenGL convention (+Y up the image) unless --convention directx.\n"
      "Size: the GPU works in bands of at most " + std::to_string(kNormalMapBandBytes >> 20) +
      " MiB of rows (or maxTexelBufferElements x 4 bytes, if smaller).\n"
      "One row of heights and its " + std::to_string(2 * NORMALMAP_HALO) + " halo rows (" +
      std::to_string(kNormalMapRowBytesPerTexel) + " bytes a texel) must fit a band: up to " +
      std::to_string(normalMapMaxWidth(kNormalMapBandBytes, Encoding::Float32)) + " texels wide\n"
      "(maxTexelBufferElements / " + std::to_string(kNormalMapRowBytesPerTexel / 4) +
      " on devices with fewer than " + std::to_string(kNormalMapBandBytes / 4) +
      "). Any height: host memory holds the heights\n"
      "(4 bytes a texel) and two band buffers; the output is streamed to the file. --cpu has no width limit.\n"
      "Example: vkdemo normals height.png -o normal.png --strength 8");
  cmd->add_option("INPUT", o->input, "Height image (PNG 8/16-bit, EXR, TIFF, JPEG ... anything OpenImageIO reads)")
      ->required();
  cmd->add_option("-o,--output", o->output, "Normal map to write (.png, .tif, .exr ...; written atomically)")->required();
  cmd->add_option("--strength", o->strength,
                  "S, relief depth in texels per unit of height: n = normalize(-S dh/dx, -S dh/dy, 1). Default 8: "
                  "a full-range step over 8 texels tilts the normal 45 degrees")
      ->check(numberIn({1e-3, 1e4}));
  cmd->add_option_function<std::string>(
         "--filter",
         [o](const std::string& name) {
           static const std::map<std::string, GradientFilter> filters{{"central", GradientFilter::Central},
                                                                      {"central4", GradientFilter::Central4},
                                                                      {"sobel", GradientFilter::Sobel},
                                                                      {"scharr", GradientFilter::Scharr}};
           if (name == "auto") o->filter.reset();
           else o->filter = filters.at(name);
         },
         "Gradient kernel, all unit gain: central, central4 (five-point, fourth order), sobel, scharr, or auto "
         "(default): the one with the least expected error on this image, from its quantisation step against "
         "its fine detail")
      ->transform(CLI::IsMember({"auto", "central", "central4", "sobel", "scharr"}, CLI::ignore_case))
      ->default_str("auto");
  std::map<std::string, Wrap> wraps{{"repeat", Wrap::Repeat}, {"clamp", Wrap::Clamp}, {"mirror", Wrap::Mirror}};
  cmd->add_option("--wrap", o->wrap, "Edge addressing: repeat (tileable), clamp, mirror")
      ->transform(oneOf(wraps))
      ->default_str("repeat");
  std::map<std::string, Convention> conventions{{"opengl", Convention::OpenGL}, {"directx", Convention::DirectX}};
  cmd->add_option("--convention", o->convention, "opengl (+Y up the image; glTF, Blender) or directx (green flipped)")
      ->transform(oneOf(conventions))
      ->default_str("opengl");
  std::map<std::string, Channel> channels{
      {"luma", Channel::Luma}, {"r", Channel::R}, {"g", Channel::G}, {"b", Channel::B}, {"a", Channel::A}};
  cmd->add_option("--channel", o->channel, "How a colour image becomes heights: luma (Rec. 709), r, g, b or a")
      ->transform(oneOf(channels))
      ->default_str("luma");
  cmd->add_option("--bits", o->bits, "8 or 16 bits per channel for PNG/TIFF output (default: 16 when the input has "
                                     "more than 8 bits, else 8); .exr output is always 32-bit float")
      ->check(CLI::IsMember({8, 16}));
  cmd->add_flag("--cpu", o->cpu, "Run the plain C++ reference of the same arithmetic instead of the GPU");
  addDecodeLimitOptions(*cmd, o->limits);
  addDeviceOptions(*cmd, o->device);
  return [o, cmd] {
    if (cmd->parsed()) runNormals(*o);
  };
}

} // namespace vkdemo
