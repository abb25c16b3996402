// `vkdemo tangents IN -o OUT.glb`: the model written back with TANGENT on every triangle
// primitive that lacks it (all of them with --force), so any engine gets the frames vkdemo and
// the bakers use.
#include "cli/commands.h"
#include "cli/option_checks.h"
#include "core/gltf_tangents.h"
#include "core/image_io.h"

#include <chrono>
#include <cstdio>
#include <memory>

namespace vkdemo {
namespace {

struct TangentsOptions {
  std::string input, output;
  TangentMethod method = TangentMethod::MikkTSpace;
  bool force = false;
};

void runTangents(const TangentsOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  checkGltfOutputPath(o.output);
  tinygltf::Model model = foldingLibraryStderr([&] { return readGltfModel(o.input); });
  const GltfTangentReport r = addTangents(model, o.method, o.force, o.input);
  for (const std::string& note : r.notes) std::fprintf(stderr, "vkdemo: warning: %s\n", note.c_str());
  writeGltfModel(model, o.output);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::string kept;
  if (r.primitivesKept) kept = ", " + std::to_string(r.primitivesKept) + " kept the file's TANGENT (--force recomputes)";
  std::string skipped;
  if (r.primitivesSkipped) skipped = ", " + std::to_string(r.primitivesSkipped) + " left as they were (no triangles, normals or uvs)";
  std::string strips;
  if (r.stripsConverted) strips = ", " + std::to_string(r.stripsConverted) + " strips/fans now triangle lists";
  std::printf("wrote %s: %zu primitives given TANGENT (%s)%s%s%s; vertices %zu in, %zu out (%zu split); %.0f ms\n",
              o.output.c_str(), r.primitivesProcessed, toString(o.method), kept.c_str(), skipped.c_str(), strips.c_str(),
              r.verticesIn, r.verticesOut, r.verticesSplit, ms);
}

} // namespace

Runner addTangentsCommand(CLI::App& app) {
  auto o = std::make_shared<TangentsOptions>();
  CLI::App* cmd = app.add_subcommand("tangents", "Write a glTF model with tangent frames (TANGENT) added");
  cmd->footer("Every triangle primitive without TANGENT gets one; vertices are split only where their corners need\n"
              "different frames, every other attribute and everything else in the file is kept. Strips and fans are\n"
              "written as triangle lists. Images and buffers from other files are embedded in the output.\n"
              "Example: vkdemo tangents scan.glb -o scan_with_tangents.glb");
  cmd->add_option("INPUT", o->input, "glTF 2.0 model (.gltf or .glb)")->required();
  cmd->add_option("-o,--output", o->output, "Model to write: .glb, or .gltf with NAME.bin beside it (written atomically)")
      ->required();
  std::map<std::string, TangentMethod> methods{{"mikktspace", TangentMethod::MikkTSpace}, {"average", TangentMethod::Average}};
  cmd->add_option("--tangents", o->method, "mikktspace (what glTF asks for) or average (the lecture notes' method)")
      ->transform(CLI::CheckedTransformer(methods, CLI::ignore_case))
      ->default_str("mikktspace");
  cmd->add_flag("--force", o->force, "Recompute TANGENT where the file has it too (default: keep the file's)");
  return [o, cmd] {
    if (cmd->parsed()) runTangents(*o);
  };
}

} // namespace vkdemo
