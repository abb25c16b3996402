// Writes the image fuzzer's seed corpus: small valid files of every format OpenImageIO writes
// here (8/16-bit, float, tiled, colour, alpha), the same cut short and byte-flipped, and
// headers that declare absurd sizes. Usage: fuzz_image_seeds tests/fuzz/image/corpus
#include "crafted_images.h"
#include "formats.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace vkdemo;

namespace {

std::string folder;
int written = 0;

// One corpus entry: the extension's index, then the file.
void seed(const std::string& name, const char* ext, const std::string& bytes) {
  size_t index = 0;
  while (std::strcmp(fuzz::kExtensions[index], ext) != 0) ++index;
  std::ofstream(folder + "/" + name, std::ios::binary) << char(index) << bytes;
  ++written;
}

std::string encode(const char* ext, int w, int h, int channels, OIIO::TypeDesc type, int tile) {
  std::string path = folder + "/.scratch." + ext;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return {};
  OIIO::ImageSpec spec(w, h, channels, type);
  spec.tile_width = spec.tile_height = tile;
  std::vector<float> v(size_t(w) * h * channels);
  for (size_t i = 0; i < v.size(); ++i) v[i] = float((i * 37) % 101) / 100.0f;
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, v.data()) || !out->close()) return {};
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  std::remove(path.c_str());
  return s.str();
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_FOLDER\n", argv[0]);
    return 2;
  }
  folder = argv[1];
  struct Kind {
    const char* ext;
    int channels;
    OIIO::TypeDesc type;
    int tile;
  };
  const Kind kinds[] = {
      {"png", 1, OIIO::TypeDesc::UINT8, 0},  {"png", 1, OIIO::TypeDesc::UINT16, 0}, {"png", 4, OIIO::TypeDesc::UINT8, 0},
      {"tif", 1, OIIO::TypeDesc::UINT16, 0}, {"tif", 1, OIIO::TypeDesc::FLOAT, 0},  {"tif", 3, OIIO::TypeDesc::UINT8, 16},
      {"exr", 1, OIIO::TypeDesc::HALF, 0},   {"exr", 1, OIIO::TypeDesc::FLOAT, 16}, {"jpg", 3, OIIO::TypeDesc::UINT8, 0},
      {"jpg", 1, OIIO::TypeDesc::UINT8, 0},  {"bmp", 3, OIIO::TypeDesc::UINT8, 0},  {"hdr", 3, OIIO::TypeDesc::FLOAT, 0},
      {"tga", 4, OIIO::TypeDesc::UINT8, 0},  {"pgm", 1, OIIO::TypeDesc::UINT16, 0}, {"ppm", 3, OIIO::TypeDesc::UINT8, 0},
      {"gif", 3, OIIO::TypeDesc::UINT8, 0},  {"webp", 3, OIIO::TypeDesc::UINT8, 0}, {"dpx", 3, OIIO::TypeDesc::UINT16, 0},
      {"sgi", 1, OIIO::TypeDesc::UINT8, 0},  {"jp2", 1, OIIO::TypeDesc::UINT8, 0},
  };
  int k = 0;
  for (const Kind& kind : kinds) {
    std::string bytes = encode(kind.ext, 20, 12, kind.channels, kind.type, kind.tile);
    if (bytes.empty()) {
      std::fprintf(stderr, "cannot write a .%s seed\n", kind.ext);
      return 1;
    }
    std::string name = std::to_string(k++) + "-" + kind.ext;
    seed(name + "-valid", kind.ext, bytes);
    seed(name + "-cut", kind.ext, bytes.substr(0, bytes.size() / 2));
    std::string flipped = bytes;
    for (size_t i = 7; i < flipped.size(); i += 29) flipped[i] = char(~flipped[i]);
    seed(name + "-flipped", kind.ext, flipped);
  }
  // Headers that declare more than any machine holds, or overflow 32-bit size arithmetic.
  seed("huge-png", "png", test::craftPngHeader(100000, 100000));
  seed("channels-tif", "tif", test::craftTiff(16777216, 1, 256, 8, false, std::string(64, '\0')));
  seed("tall-float-tif", "tif", test::craftTiff(1073741824, 4, 1, 32, true, std::string(16, '\0')));
  seed("unknown-img", "img", "not an image at all\n");
  std::printf("wrote %d seeds to %s\n", written, folder.c_str());
  return 0;
}
