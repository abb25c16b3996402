// vkdemo --window on a virtual X server (Xvfb) and lavapipe: scripted runs with validation
// (synchronisation validation and the swapchain included), screenshots against the offscreen
// render of the same view, a resize, and the case with no display.
#include "cli/window/viewer_controls.h"
#include "core/scene/builtin_scene.h"
#include "core/scene/environment.h"
#include "gpu/render/frame.h"
#include "gpu/window/swapchain.h"
#include "test_util.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <chrono>
#include <csignal>
#include <sys/wait.h>

namespace vkdemo::test {
namespace {

// An X server of this test's own. Xvfb picks a free display number itself and writes it to
// -displayfd: xvfb-run -a guesses one from lock files, which two tests starting at once (ctest
// -j) can both take.
class VirtualDisplay {
public:
  VirtualDisplay() {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(fds[0]);
      const std::string fd = std::to_string(fds[1]);
      ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    std::string number;
    char c;
    while (::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    ::close(fds[0]);
    if (!number.empty()) display_ = ":" + number;
  }
  ~VirtualDisplay() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  VirtualDisplay(const VirtualDisplay&) = delete;
  VirtualDisplay& operator=(const VirtualDisplay&) = delete;
  // Empty when Xvfb did not start (the package xvfb is missing).
  const std::string& display() const { return display_; }

private:
  pid_t pid_ = -1;
  std::string display_;
};

class WindowTest : public ::testing::Test {
public:
  VirtualDisplay x;
  TempDir dir;
  void SetUp() override { ASSERT_FALSE(x.display().empty()) << "Xvfb did not start (apt-get install xvfb)"; }
  RunResult window(std::vector<std::string> args) {
    args.insert(args.begin(), "--window");
    return runVkdemo(args, "", "env DISPLAY=" + x.display());
  }
};

OIIO::ImageBuf readRgb(const std::string& path) {
  OIIO::ImageBuf img(path);
  EXPECT_TRUE(img.read(0, 0, true, OIIO::TypeDesc::UINT8)) << path << ": " << img.geterror();
  return OIIO::ImageBufAlgo::channels(img, 3, {0, 1, 2});
}

// Renders `args` offscreen and in the window (no overlay) at `size`, and compares the two.
// The same pipelines draw both (only the attachment format differs, B8G8R8A8 vs R8G8B8A8, both
// sRGB), so the images should agree to the encoding's last bit; the tolerance allows one step of
// 8-bit sRGB rounding (1/255) on any pixel and nothing more on average.
OIIO::ImageBufAlgo::CompareResults windowVersusOffscreen(WindowTest& t, const std::vector<std::string>& args,
                                                         const std::string& size, const std::vector<std::string>& extra,
                                                         const std::string& shotName) {
  std::vector<std::string> offscreen = args;
  offscreen.insert(offscreen.end(), {"--size", size, "-o", t.dir.path("offscreen.png")});
  auto off = runVkdemo(offscreen);
  EXPECT_EQ(off.exitCode, 0) << off.err;
  std::vector<std::string> windowed = args;
  windowed.insert(windowed.end(), {"--size", size, "--no-ui", "--frames", "4", "--screenshot", t.dir.path(shotName)});
  windowed.insert(windowed.end(), extra.begin(), extra.end());
  auto win = t.window(windowed);
  EXPECT_EQ(win.exitCode, 0) << win.err;
  OIIO::ImageBuf a = readRgb(t.dir.path(shotName)), b = readRgb(t.dir.path("offscreen.png"));
  EXPECT_EQ(a.spec().width, b.spec().width);
  EXPECT_EQ(a.spec().height, b.spec().height);
  return OIIO::ImageBufAlgo::compare(a, b, 1.5f / 255.0f, 0.5f / 255.0f); // nwarn: pixels off by one step
}

TEST_F(WindowTest, ScriptedRunWithOverlayWritesTheScreenshot) {
  auto r = window({"--mode", "pom", "--size", "320x240", "--frames", "5", "--screenshot", dir.path("shot.png")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
  OIIO::ImageBuf shot = readRgb(dir.path("shot.png"));
  EXPECT_EQ(shot.spec().width, 320);
  EXPECT_EQ(shot.spec().height, 240);
  // The overlay's panel sits in the top-left corner: the image there differs from the scene's.
  auto plainCmp = windowVersusOffscreen(*this, {"--mode", "pom"}, "320x240", {}, "plain.png");
  EXPECT_EQ(plainCmp.nfail, 0u);
  OIIO::ImageBuf plain = readRgb(dir.path("plain.png"));
  auto panel = OIIO::ImageBufAlgo::compare(OIIO::ImageBufAlgo::cut(shot, OIIO::ROI(0, 120, 0, 80)),
                                           OIIO::ImageBufAlgo::cut(plain, OIIO::ROI(0, 120, 0, 80)), 0.02f, 0.02f);
  EXPECT_GT(panel.nfail, 1000u) << "no overlay in the screenshot";
}

TEST_F(WindowTest, ScreenshotMatchesTheOffscreenRender) {
  // Not compare: the offscreen image has its labels drawn in, the window draws them in the overlay.
  for (const char* mode : {"normal", "pom"}) {
    auto cmp = windowVersusOffscreen(*this, {"--mode", mode, "--camera", "40,30,4"}, "256x160", {}, "shot.png");
    EXPECT_EQ(cmp.nfail, 0u) << mode << ": max error " << cmp.maxerror << " at " << cmp.maxx << "," << cmp.maxy;
    EXPECT_LT(cmp.meanerror, 0.5 / 255.0) << mode;
    std::printf("%s: window vs offscreen, max %.0f/255, mean %.4f/255, %zu pixels differ\n", mode, cmp.maxerror * 255.0,
                cmp.meanerror * 255.0, size_t(cmp.nwarn));
  }
}

TEST_F(WindowTest, TheComparisonSeesADifferentView) {
  // The window at another camera: the tolerance of the test above would notice.
  auto cmp = windowVersusOffscreen(*this, {"--mode", "pom"}, "256x160", {"--camera", "30,28,4.6"}, "shot.png");
  EXPECT_GT(cmp.nfail, 100u);
  std::printf("camera 5 degrees round: %zu of %d pixels beyond the tolerance\n", size_t(cmp.nfail), 256 * 160);
}

TEST_F(WindowTest, ResizeDuringTheRunSurvives) {
  // Frames 0–2 at 256x160, then the window is 288x200: the last frame must be the offscreen
  // render at the new size (a new swapchain, depth image and aspect ratio).
  auto off = runVkdemo({"--mode", "parallax", "--size", "288x200", "-o", dir.path("offscreen.png")});
  ASSERT_EQ(off.exitCode, 0) << off.err;
  auto r = window({"--mode", "parallax", "--size", "256x160", "--frames", "6", "--resize-at", "3", "288x200",
                   "--screenshot", dir.path("shot.png")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
  OIIO::ImageBuf a = readRgb(dir.path("shot.png")), b = readRgb(dir.path("offscreen.png"));
  ASSERT_EQ(a.spec().width, 288);
  ASSERT_EQ(a.spec().height, 200);
  // With the overlay off the image is the scene's alone.
  auto r2 = window({"--mode", "parallax", "--size", "256x160", "--frames", "6", "--resize-at", "3", "288x200",
                    "--no-ui", "--screenshot", dir.path("plain.png")});
  ASSERT_EQ(r2.exitCode, 0) << r2.err;
  auto cmp = OIIO::ImageBufAlgo::compare(readRgb(dir.path("plain.png")), b, 1.5f / 255.0f, 1.5f / 255.0f);
  EXPECT_EQ(cmp.nfail, 0u) << "max error " << cmp.maxerror;
}

TEST_F(WindowTest, NoVsyncRunsToo) {
  auto r = window({"--mode", "normal", "--size", "160x120", "--frames", "4", "--no-vsync"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
}

TEST(WindowCli, NoDisplayFailsInOneLine) {
  TempDir dir;
  auto r = runVkdemo({"--window", "--frames", "2", "--screenshot", dir.path("s.png")}, "",
                     "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_NE(r.exitCode, 0);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_EQ(r.errLines()[0].rfind("vkdemo: --window: no display", 0), 0u) << r.err;
  EXPECT_TRUE(dir.entries().empty());
}

TEST(WindowCli, WindowOptionsNeedTheWindow) {
  TempDir dir;
  auto r = runVkdemo({"--frames", "3", "-o", dir.path("x.png")});
  EXPECT_NE(r.exitCode, 0);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("only with --window"), std::string::npos);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(WindowCli, BadResizeIsOneLine) {
  auto r = runVkdemo({"--window", "--resize-at", "3", "0x100"}, "", "env -u DISPLAY");
  EXPECT_NE(r.exitCode, 0);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("--resize-at 3 0x100"), std::string::npos) << r.err;
}

// --- the parts without a window ------------------------------------------------------------

// The window's relief depth slider: a new depth remakes the normal maps in place, and the
// image is then the one a fresh start at that depth gives, exactly.
class ReliefDepthTest : public GpuTest {};

TEST_F(ReliefDepthTest, RemadeNormalMapsMatchAFreshStart) {
  const Scene scene = makeBuiltinScene(128);
  const EnvironmentImage sky = makeSkyEnvironment();
  const auto views = viewsForMode("normal", {160, 96});
  constexpr float kDeep = 0.06f;
  const RenderSettings deep;
  FrameSetup fresh, remade;
  createFrameSetup(ctx, fresh, scene, sky, kDeep, 160, 96);
  const std::vector<uint8_t> expected = renderFrame(ctx, fresh, views, deep).rgba;
  const float freshStrength = fresh.scene.normalStrength;
  destroyFrameSetup(ctx, fresh);

  createFrameSetup(ctx, remade, scene, sky, kBuiltinReliefDepth, 160, 96);
  const std::vector<uint8_t> before = renderFrame(ctx, remade, views, deep).rgba;
  const auto t0 = std::chrono::steady_clock::now();
  setReliefDepth(ctx, remade.scene, scene, kDeep, remade.normalPass);
  std::printf("normal maps remade in %.0f ms (compute pass %.2f ms)\n",
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(),
              remade.scene.normalMapMs);
  const std::vector<uint8_t> after = renderFrame(ctx, remade, views, deep).rgba;
  EXPECT_FLOAT_EQ(remade.scene.normalStrength, freshStrength);
  EXPECT_EQ(remade.scene.reliefDepth, kDeep);
  destroyFrameSetup(ctx, remade);
  // Normal mapping reads only the normal map for relief: before, it showed the old depth's.
  EXPECT_NE(before, expected);
  EXPECT_EQ(after, expected);
}

TEST(Swapchain, PresentModes) {
  const std::vector<VkPresentModeKHR> all = {VK_PRESENT_MODE_FIFO_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR,
                                             VK_PRESENT_MODE_MAILBOX_KHR};
  EXPECT_EQ(choosePresentMode(all, true), VK_PRESENT_MODE_FIFO_KHR);
  EXPECT_EQ(choosePresentMode(all, false), VK_PRESENT_MODE_MAILBOX_KHR);
  EXPECT_EQ(choosePresentMode({VK_PRESENT_MODE_FIFO_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR}, false),
            VK_PRESENT_MODE_IMMEDIATE_KHR);
  EXPECT_EQ(choosePresentMode({VK_PRESENT_MODE_FIFO_KHR}, false), VK_PRESENT_MODE_FIFO_KHR);
}

TEST(Swapchain, SrgbFormatOnly) {
  const VkSurfaceFormatKHR unorm{VK_FORMAT_B8G8R8A8_UNORM, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
  const VkSurfaceFormatKHR srgb{VK_FORMAT_B8G8R8A8_SRGB, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
  EXPECT_EQ(chooseSurfaceFormat({unorm, srgb}).format, VK_FORMAT_B8G8R8A8_SRGB);
  EXPECT_THROW(chooseSurfaceFormat({unorm}), std::runtime_error);
}

// Where a world point lands in a width×height window, in pixels (row 0 at the top).
glm::vec2 project(const ViewSettings& view, glm::vec3 p, float width, float height) {
  glm::vec4 c = viewProjection(view, width / height) * glm::vec4(p, 1.0f);
  glm::vec2 ndc = glm::vec2(c) / c.w;
  return {(ndc.x * 0.5f + 0.5f) * width, (ndc.y * 0.5f + 0.5f) * height};
}

TEST(ViewerControls, PanKeepsThePointUnderTheCursor) {
  ViewSettings view;
  const glm::vec3 grabbed = view.target; // the point at the centre of the window
  panCamera(view, 40.0f, -25.0f, 480.0f);
  const glm::vec2 at = project(view, grabbed, 640.0f, 480.0f);
  EXPECT_NEAR(at.x, 320.0f + 40.0f, 0.01f);
  EXPECT_NEAR(at.y, 240.0f - 25.0f, 0.01f);
}

TEST(ViewerControls, OrbitTurnsTheSceneWithTheMouse) {
  ViewSettings view;
  view.target = {0, 0, 0};
  view.camera = {0.0f, 0.0f, 5.0f};
  // A point right of the target moves further right on screen when dragging right: the scene
  // turns with the cursor, as if grabbed.
  const glm::vec3 p{0.0f, 0.0f, 1.0f};
  const float before = project(view, p + glm::vec3(0.5f, 0, 0), 640, 480).x;
  orbitCamera(view, 30.0f, 0.0f);
  EXPECT_NEAR(view.camera.x, -30.0f * kOrbitDegPerPixel, 1e-4f);
  EXPECT_GT(project(view, p + glm::vec3(0.5f, 0, 0), 640, 480).x, before);
  // Dragging up (negative dy) lowers the camera; the poles stay out of reach.
  orbitCamera(view, 0.0f, -1000.0f);
  EXPECT_FLOAT_EQ(view.camera.y, -89.0f);
}

TEST(ViewerControls, ZoomAndDepthRange) {
  ViewSettings view;
  const float d = view.camera.z;
  zoomCamera(view, 2.0f);
  EXPECT_NEAR(view.camera.z, d * 0.81f, 1e-5f);
  zoomCamera(view, -2.0f);
  EXPECT_NEAR(view.camera.z, d, 1e-5f);
  // The planes enclose the whole bounding sphere from wherever the camera is.
  Bounds b{{-1, -1, -1}, {3, 1, 1}};
  view.target = b.center();
  fitDepthRange(view, b);
  const float centre = glm::distance(cameraPosition(view), b.center());
  EXPECT_LE(view.nearPlane, centre - b.radius());
  EXPECT_GE(view.farPlane, centre + b.radius());
  EXPECT_GT(view.nearPlane, 0.0f);
}

TEST(ViewerControls, KeysOneToSevenAreTheModes) {
  EXPECT_STREQ(modeForKey(1), "diffuse");
  EXPECT_STREQ(modeForKey(6), "pom");
  EXPECT_STREQ(modeForKey(7), "displacement");
  EXPECT_EQ(modeForKey(8), nullptr);
  EXPECT_EQ(modeForKey(0), nullptr);
  EXPECT_EQ(nextDebugChannel(DebugChannel::None), DebugChannel::Normal);
  EXPECT_EQ(nextDebugChannel(DebugChannel::Handedness), DebugChannel::None);
}

} // namespace
} // namespace vkdemo::test
