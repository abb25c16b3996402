// libFuzzer target: glTF files made by a structure-aware mutator (gltf_mutator.h), each read
// the ways vkdemo reads glTF: as `vkdemo bake` loads its meshes (loadGltf, which is
// loadGltfFromMemory with the file's folder as baseDir, then worldMesh) and as `vkdemo tangents`
// rewrites a file (readGltfModel, addTangents, writeGltfModel into an OutputSet never published).
// The model lies in a scratch folder with a texture beside it and a secret file in the folder
// above: reading anything outside the model's folder aborts (open_guard.h), and the secret's
// text in an output is a finding too. A refused file is an InputError; any other exception
// (std::terminate), a crash, a sanitizer report, or an allocation over run.sh's
// -malloc_limit_mb is a finding.
#include "gltf_mutator.h"
#include "open_guard.h"

#include "core/bake/bake.h"
#include "core/gltf/gltf_loader.h"
#include "core/gltf/gltf_tangents.h"
#include "core/gltf/gltf_writer.h"
#include "core/io/image_io.h"
#include "core/io/output_file.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>

namespace {

// 2×2 RGBA PNGs (written with Python's zlib); the secret's has a tEXt chunk holding kSecretText.
const char kTexturePng[] =
    "\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x02\x00\x00\x00\x02"
    "\x08\x06\x00\x00\x00\x72\xb6\x0d\x24\x00\x00\x00\x1b\x49\x44\x41\x54\x78\xda\x63\x38\x51\xf1\xff"
    "\x3f\x97\x88\xdc\x7f\x86\xa8\xa8\xff\xff\x1b\x1a\xfe\xff\x07\x00\x55\x27\x0a\x2a\xa5\x49\x58\xb3"
    "\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82";
const char kSecretPng[] =
    "\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x02\x00\x00\x00\x02"
    "\x08\x06\x00\x00\x00\x72\xb6\x0d\x24\x00\x00\x00\x34\x74\x45\x58\x74\x43\x6f\x6d\x6d\x65\x6e\x74"
    "\x00\x76\x6b\x64\x65\x6d\x6f\x2d\x66\x75\x7a\x7a\x2d\x73\x65\x63\x72\x65\x74\x3a\x20\x6f\x75\x74"
    "\x73\x69\x64\x65\x20\x74\x68\x65\x20\x6d\x6f\x64\x65\x6c\x20\x66\x6f\x6c\x64\x65\x72\x14\xaf\xb3"
    "\x72\x00\x00\x00\x1b\x49\x44\x41\x54\x78\xda\x63\x38\x51\xf1\xff\x3f\x97\x88\xdc\x7f\x86\xa8\xa8"
    "\xff\xff\x1b\x1a\xfe\xff\x07\x00\x55\x27\x0a\x2a\xa5\x49\x58\xb3\x00\x00\x00\x00\x49\x45\x4e\x44"
    "\xae\x42\x60\x82";
const char kSecretText[] = "vkdemo-fuzz-secret: outside the model folder";

// ROOT/secret.png, ROOT/model/ (the input and texture.png), ROOT/model/out/ (the outputs).
std::string rootFolder, modelFolder, outputFolder;

void writeFile(const std::string& path, const void* data, size_t size) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();
}

std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// What one input may make the readers allocate (--max-memory): far below run.sh's -malloc_limit_mb,
// so that a refusal is never a finding, and small enough that no refused size runs into -timeout.
constexpr uint64_t kMaxBytes = uint64_t(64) << 20;

void bakeReader(const std::string& path) {
  vkdemo::GltfLoadReport report;
  vkdemo::worldMesh(vkdemo::loadGltf(path, &report, vkdemo::TangentMethod::MikkTSpace, kMaxBytes));
}

void tangentsWriter(const std::string& path, const std::string& output) {
  tinygltf::Model m = vkdemo::readGltfModel(path, kMaxBytes);
  // force: every triangle primitive is rewritten, those with a TANGENT too (more of the writer runs).
  vkdemo::addTangents(m, vkdemo::TangentMethod::MikkTSpace, true, path, kMaxBytes);
  // Finished under temporary names in the output folder, never published (the set's end removes them).
  vkdemo::OutputSet outputs;
  vkdemo::writeGltfModel(m, output, outputs);
  for (const auto& file : std::filesystem::directory_iterator(outputFolder))
    if (readFile(file.path().string()).find(kSecretText) != std::string::npos) {
      std::fprintf(stderr, "\n==%d==ERROR: fuzz_gltf_struct: the secret file's bytes are in %s\n", int(getpid()),
                   file.path().c_str());
      std::abort();
    }
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string name = (std::filesystem::temp_directory_path() / "vkdemo-fuzz-gltf-struct-XXXXXX").string();
  if (!::mkdtemp(name.data())) std::abort();
  rootFolder = std::filesystem::canonical(name).string();
  modelFolder = rootFolder + "/model";
  outputFolder = modelFolder + "/out";
  std::filesystem::create_directories(outputFolder);
  writeFile(rootFolder + "/" + vkdemo::fuzz::kSecretName, kSecretPng, sizeof kSecretPng - 1);
  writeFile(modelFolder + "/" + vkdemo::fuzz::kTextureName, kTexturePng, sizeof kTexturePng - 1);
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove_all(rootFolder, ec);
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string input = modelFolder + (glb ? "/model.glb" : "/model.gltf");
  writeFile(input, data, size);
  // Both writers for either container (`vkdemo tangents` converts), chosen by something the
  // input keeps, so that a finding reproduces.
  const std::string output = outputFolder + (size % 2 ? "/output.glb" : "/output.gltf");
  const vkdemo::fuzz::OpenGuard guard(modelFolder);
  try {
    bakeReader(input);
  } catch (const vkdemo::InputError&) {
  }
  try {
    tangentsWriter(input, output);
  } catch (const vkdemo::InputError&) {
  }
  // Gone before the next input, which could otherwise name it in a URI.
  ::unlink(input.c_str());
  return 0;
}

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t maxSize, unsigned seed) {
  return vkdemo::fuzz::mutateGltf(data, size, maxSize, seed);
}

extern "C" size_t LLVMFuzzerCustomCrossOver(const uint8_t* a, size_t aSize, const uint8_t* b, size_t bSize, uint8_t* out,
                                            size_t maxOut, unsigned seed) {
  return vkdemo::fuzz::crossOverGltf(a, aSize, b, bSize, out, maxOut, seed);
}
