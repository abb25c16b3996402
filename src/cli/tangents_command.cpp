// `vkdemo tangents IN -o OUT.glb`: the model written back with TANGENT on every triangle
// primitive that lacks it (all of them with --force), so any engine gets the frames vkdemo and
// the bakers use.
#include "cli/commands.h"
#include "cli/option_checks.h"
#include "core/gltf/gltf_tangents.h"
#include "core/gltf/gltf_writer.h"
#include "core/io/image_io.h"

#include <chrono>
#include <malloc.h>
#include <cstdio>
#include <memory>

namespace vkdemo {
namespace {

struct TangentsOptions {
  std::string input, output;
  TangentMethod method = TangentMethod::MikkTSpace;
  bool force = false;
  uint64_t maxBytes = 0; // --max-memory; 0: half of this machine's memory
};

void runTangents(const TangentsOptions& o) {
  using Clock = std::chrono::steady_clock;
  auto msSince = [](Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); };
  const auto start = Clock::now();
  // A model passes through several copies of its size (file, parsed buffer, mesh, new buffer).
  // Large blocks from the heap rather than fresh mappings: a freed copy's pages are reused,
  // where each new mapping's first touch is a page fault (a large share of the command's time:
  // docs/benchmarks.md, "The whole `vkdemo tangents` command").
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  checkGltfOutputPath(o.output);
  tinygltf::Model model = foldingLibraryStderr([&] { return readGltfModel(o.input, o.maxBytes); });
  const double readMs = msSince(start);
  const auto t1 = Clock::now();
  const GltfTangentReport r = addTangents(model, o.method, o.force, o.input, o.maxBytes);
  const double addMs = msSince(t1);
  // A file none of whose primitives can have tangents (no TEXCOORD_0 anywhere, say) is no job done.
  if (r.primitivesProcessed + r.primitivesKept == 0)
    throw InputError((r.notes.empty() ? o.input + ": has no triangle primitive"
                                      : r.notes.front() + (r.notes.size() > 1 ? " (and " + std::to_string(r.notes.size() - 1) +
                                                                                    " more primitives skipped)" : "")) +
                     "; no primitive can get tangents, so nothing was written");
  for (const std::string& note : r.notes) std::fprintf(stderr, "vkdemo: warning: %s, left as it was\n", note.c_str());
  const auto t2 = Clock::now();
  writeGltfModel(model, o.output);
  const double writeMs = msSince(t2), ms = msSince(start);
  std::string kept;
  if (r.primitivesKept) kept = ", " + std::to_string(r.primitivesKept) + " kept the file's TANGENT (--force recomputes)";
  std::string skipped;
  if (r.primitivesSkipped) skipped = ", " + std::to_string(r.primitivesSkipped) + " left as they were (no triangles, normals or uvs)";
  std::string strips;
  if (r.stripsConverted) strips = ", " + std::to_string(r.stripsConverted) + " strips/fans now triangle lists";
  std::printf("wrote %s: %zu primitives given TANGENT (%s)%s%s%s; vertices %zu in, %zu out (%zu split); %.0f ms (read "
              "%.0f, tangents %.0f, copies %.0f, write %.0f)\n",
              o.output.c_str(), r.primitivesProcessed, toString(o.method), kept.c_str(), skipped.c_str(), strips.c_str(),
              r.verticesIn, r.verticesOut, r.verticesSplit, ms, readMs, r.tangentsMs, addMs - r.tangentsMs, writeMs);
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
  cmd->add_option("-o,--output", o->output,
                  "Model to write: .glb, or .gltf with NAME.bin beside it (NAME.1.bin, NAME.2.bin ... where that name "
                  "is taken: the .bin the replaced NAME.gltf used goes once the new one is in place; written atomically, "
                  "in place too)")
      ->required();
  std::map<std::string, TangentMethod> methods{{"mikktspace", TangentMethod::MikkTSpace}, {"average", TangentMethod::Average}};
  cmd->add_option("--tangents", o->method, "mikktspace (what glTF asks for) or average (the lecture notes' method)")
      ->transform(CLI::CheckedTransformer(methods, CLI::ignore_case))
      ->default_str("mikktspace");
  cmd->add_flag("--force", o->force, "Recompute TANGENT where the file has it too (default: keep the file's)");
  addMaxMemoryOption(*cmd, o->maxBytes, "a model whose reading", ": its buffers and images");
  return [o, cmd] {
    if (cmd->parsed()) runTangents(*o);
  };
}

} // namespace vkdemo
