// The edges between the layers (issue 10, item 7): the modes in one list, tied to the shaders'
// numbers; gpu/ errors in gpu/'s own terms, the command line adding its option names.
#include "cli/option_checks.h"
#include "gpu/render/frame.h"
#include "gpu/offscreen.h"
#include "test_util.h"

#include <cstring>

using namespace vkdemo;
using namespace vkdemo::test;

TEST(RenderModes, OneListNamesEveryModeAndParsesBack) {
  for (const RenderModeName& m : kRenderModes) {
    EXPECT_STREQ(toString(m.mode), m.name);
    EXPECT_EQ(renderModeNamed(m.name), m.mode);
    EXPECT_EQ(parseRenderMode(m.name), m.mode);
  }
  EXPECT_EQ(renderModeNames(), "diffuse, normal, bump, parallax, steep, pom, displacement");
  EXPECT_EQ(int(RenderMode::Pom), MODE_POM); // the static_asserts of render_mode.h hold the rest
  EXPECT_FALSE(renderModeNamed("compare")) << "a figure of several modes, not a mode";
  try {
    parseRenderMode("shiny");
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "--mode shiny: unknown mode (diffuse, normal, bump, parallax, steep, pom, displacement, compare)");
  }
}

namespace {

// `f` must throw, with a message that names no command-line option.
template <class F> void expectOwnTerms(F f, const char* what) {
  try {
    f();
    ADD_FAILURE() << what << ": no throw";
  } catch (const std::exception& e) {
    EXPECT_EQ(std::strstr(e.what(), "--"), nullptr) << what << ": " << e.what();
  }
}

} // namespace

class GpuErrors : public GpuTest {};

TEST_F(GpuErrors, NameNoCommandLineOption) {
  OffscreenTarget target;
  const VkExtent2D most = maxOffscreenExtent(ctx);
  EXPECT_GE(most.width, 4096u); // Vulkan's required minimum of maxFramebufferWidth
  expectOwnTerms([&] { createOffscreenTarget(ctx, target, 0, 16); }, "empty target");
  expectOwnTerms([&] { createOffscreenTarget(ctx, target, most.width + 1, 16); }, "target too wide");
  expectOwnTerms([&] { createOffscreenTarget(ctx, target, 16, most.height + 1); }, "target too tall");
  expectOwnTerms([&] { viewsForMode("shiny", {16, 16}); }, "unknown mode");
  Context other;
  ContextOptions options;
  options.validate = true;
  options.deviceIndex = 1000;
  try {
    createContext(other, options);
    ADD_FAILURE() << "device 1000 was accepted";
  } catch (const NoSuchDeviceError& e) {
    EXPECT_EQ(e.index, 1000);
    EXPECT_GE(e.count, 1);
    EXPECT_EQ(std::strstr(e.what(), "--"), nullptr) << e.what();
  }
  destroyContext(other);
}
