// `vkdemo material`: the built-in scene's procedural material as image files, so the height
// field the renderer uses can be inspected, or fed to `vkdemo normals`.
#include "cli/commands.h"
#include "cli/option_checks.h"
#include "core/io/image_io.h"
#include "core/maps/material.h"
#include "core/io/output_file.h"

#include <algorithm>
#include <cstdio>
#include <memory>

namespace vkdemo {

Runner addMaterialCommand(CLI::App& app) {
  struct Options {
    std::string height = "cobbles-height.png", albedo;
    int size = 1024;
    uint32_t seed = 1;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("material", "Write the built-in procedural cobble material (16-bit height, albedo)");
  cmd->add_option("-o,--height", o->height, "Height image to write (16-bit grey; 1 = highest)")->capture_default_str();
  cmd->add_option("--albedo", o->albedo, "Also write the albedo (sRGB colour) here");
  cmd->add_option("--size", o->size, "Texels per side")->capture_default_str()->check(numberIn({16, 8192, false, false, true}));
  cmd->add_option("--seed", o->seed, "Random seed of the stone layout")->capture_default_str();
  return [o, cmd] {
    if (!cmd->parsed()) return;
    checkDistinctOutputs({{"--height", o->height}, {"--albedo", o->albedo}});
    checkOutputPath(o->height);
    if (!o->albedo.empty()) checkOutputPath(o->albedo);
    Material m = makeCobbles(o->size, o->seed);
    std::vector<uint16_t> h(m.height.size());
    for (size_t i = 0; i < h.size(); ++i) h[i] = uint16_t(std::clamp(m.height[i], 0.0f, 1.0f) * 65535.0f + 0.5f);
    // Both files appear together or neither does.
    OutputSet outputs;
    ImageFileWriter writer(o->height, m.size, m.size, 1, OIIO::TypeDesc::UINT16);
    writer.writeRows(0, m.size, h.data(), 2);
    outputs.add(writer.finish());
    if (!o->albedo.empty()) outputs.add(encodeRgba8(o->albedo, m.size, m.size, m.albedo.data()));
    outputs.publish();
    std::printf("wrote %s (%dx%d, 16-bit height)\n", o->height.c_str(), m.size, m.size);
    if (!o->albedo.empty()) std::printf("wrote %s (%dx%d, sRGB albedo)\n", o->albedo.c_str(), m.size, m.size);
  };
}

} // namespace vkdemo
