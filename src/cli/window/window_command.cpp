#include "cli/window/window_command.h"

#include "cli/option_checks.h"
#include "cli/window/viewer_controls.h"
#include "core/maps/height_image.h"
#include "core/io/output_file.h"
#include "core/io/scope_exit.h"
#include "gpu/render/frame.h"
#include "gpu/window/overlay.h"
#include "gpu/window/swapchain.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <array>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <stdexcept>
#include <thread>

namespace vkdemo {

void addWindowOptions(CLI::App& app, WindowOptions& o) {
  app.add_flag("--window", o.enabled,
               "Open a window instead of writing an image: orbit, switch modes and tune every parameter live "
               "(the README has the keys and mouse map)");
  app.add_option("--frames", o.frames, "With --window: close after N frames (scripted runs, tests)")
      ->check(numberIn({1, 1e6, false, false, true}));
  app.add_option("--screenshot", o.screenshot, "With --window: save the last frame to FILE (PNG, or any format OpenImageIO writes)");
  app.add_option("--resize-at", o.resizeAt, "With --window: resize the window to WxH before frame K (K WxH)")
      ->expected(2);
  app.add_flag("--no-ui", o.noUi, "With --window: no overlay");
  app.add_flag("--no-vsync", o.noVsync, "With --window: present without waiting for vertical blank (MAILBOX or IMMEDIATE)");
}

void checkWindowOptionsUnused(const WindowOptions& o) {
  if (o.frames || !o.screenshot.empty() || !o.resizeAt.empty() || o.noUi || o.noVsync)
    throw UsageError("--frames, --screenshot, --resize-at, --no-ui and --no-vsync apply only with --window");
}

namespace {

struct ResizeAt {
  int frame = -1; // none
  VkExtent2D size{};
};

ResizeAt parseResizeAt(const std::vector<std::string>& args) {
  ResizeAt r;
  if (args.empty()) return r;
  static const std::regex frameRe(R"(^\d{1,7}$)"), sizeRe(R"(^(\d{1,5})[xX](\d{1,5})$)");
  std::smatch m;
  if (!std::regex_match(args[0], frameRe) || !std::regex_match(args[1], m, sizeRe) || std::stoul(m[1]) == 0 ||
      std::stoul(m[2]) == 0)
    throw UsageError("--resize-at " + args[0] + " " + args[1] + ": expected a frame number and WxH, e.g. 3 400x300");
  r.frame = std::stoi(args[0]);
  r.size = {uint32_t(std::stoul(m[1])), uint32_t(std::stoul(m[2]))};
  return r;
}

// GLFW reports errors through a callback; the last one explains a failed call in one line.
std::string lastGlfwError;
void recordGlfwError(int, const char* description) { lastGlfwError = description; }

struct GlfwLibrary {
  GlfwLibrary() {
    glfwSetErrorCallback(recordGlfwError);
    if (!glfwInit())
      throw std::runtime_error("--window: no display to open a window on (" + lastGlfwError +
                               "); the offscreen path (without --window) needs none");
  }
  ~GlfwLibrary() { glfwTerminate(); }
  GlfwLibrary(const GlfwLibrary&) = delete;
  GlfwLibrary& operator=(const GlfwLibrary&) = delete;
};

const char* presentModeName(VkPresentModeKHR mode) {
  switch (mode) {
  case VK_PRESENT_MODE_FIFO_KHR: return "fifo (vsync)";
  case VK_PRESENT_MODE_MAILBOX_KHR: return "mailbox";
  case VK_PRESENT_MODE_IMMEDIATE_KHR: return "immediate";
  default: return "other";
  }
}

// Everything a frame in flight owns: its commands, its fence, the semaphore its acquire
// signals, and its timestamps (read once its fence says it finished: never a blocking read).
struct FrameSlot {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence done = VK_NULL_HANDLE;
  VkSemaphore acquired = VK_NULL_HANDLE;
  GpuTimer timer;
  std::vector<std::string> passNames; // of the frame last submitted in this slot
  bool submitted = false;
};

struct Viewer {
  GLFWwindow* window = nullptr;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  Swapchain swapchain;
  Image depth;
  Overlay overlay;
  bool ui = false;
  NormalMapPass normalPass;
  SceneGpu scene;
  Renderer renderer;
  std::array<FrameSlot, kFramesInFlight> slots;
  uint32_t slot = 0;
  bool vsync = true;
  bool swapchainStale = false;

  ViewerState state;
  PanelInfo info;
  // Mouse dragging.
  bool orbiting = false, panning = false;
  double lastX = 0, lastY = 0;
  int screenshots = 0;
};

// --- input: GLFW callbacks, after ImGui's own have had the event ----------------------------

Viewer& viewerOf(GLFWwindow* w) { return *static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }
bool uiWantsMouse(const Viewer& v) { return v.ui && ImGui::GetIO().WantCaptureMouse; }
bool uiWantsKeys(const Viewer& v) { return v.ui && ImGui::GetIO().WantCaptureKeyboard; }

void onKey(GLFWwindow* w, int key, int, int action, int) {
  Viewer& v = viewerOf(w);
  if (action != GLFW_PRESS || uiWantsKeys(v)) return;
  ViewerState& s = v.state;
  if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(w, GLFW_TRUE);
  else if (key >= GLFW_KEY_1 && key <= GLFW_KEY_9 && modeForKey(key - GLFW_KEY_0)) s.mode = modeForKey(key - GLFW_KEY_0);
  else if (key == GLFW_KEY_C) s.mode = "compare";
  else if (key == GLFW_KEY_D) s.settings.debug = nextDebugChannel(s.settings.debug);
  else if (key == GLFW_KEY_W && v.info.wireframe) s.settings.wireframe = !s.settings.wireframe;
  else if (key == GLFW_KEY_P) s.screenshot = true;
  else if (key == GLFW_KEY_H) s.showPanel = !s.showPanel;
}

void onMouseButton(GLFWwindow* w, int button, int action, int) {
  Viewer& v = viewerOf(w);
  if (action == GLFW_RELEASE) {
    v.orbiting = v.panning = false;
    return;
  }
  if (uiWantsMouse(v)) return;
  glfwGetCursorPos(w, &v.lastX, &v.lastY);
  if (button == GLFW_MOUSE_BUTTON_LEFT) v.orbiting = true;
  else v.panning = true;
}

void onCursor(GLFWwindow* w, double x, double y) {
  Viewer& v = viewerOf(w);
  const float dx = float(x - v.lastX), dy = float(y - v.lastY);
  v.lastX = x;
  v.lastY = y;
  if (!v.orbiting && !v.panning) return;
  ViewSettings& view = v.state.settings.view;
  if (v.orbiting) orbitCamera(view, dx, dy);
  else panCamera(view, dx, dy, float(std::max(1u, v.swapchain.extent.height)));
  if (!v.info.model) return;
  fitDepthRange(view, v.scene.bounds);
}

void onScroll(GLFWwindow* w, double, double dy) {
  Viewer& v = viewerOf(w);
  if (uiWantsMouse(v)) return;
  zoomCamera(v.state.settings.view, float(dy));
  if (v.info.model) fitDepthRange(v.state.settings.view, v.scene.bounds);
}

// --- GPU objects -------------------------------------------------------------------------------

void createDepth(const Context& ctx, Viewer& v) {
  createImage(ctx, v.depth, v.swapchain.extent.width, v.swapchain.extent.height, chooseDepthFormat(ctx),
              VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
}

// The window's size now (waiting while it is minimised); the swapchain and what has its size
// are made again when it differs.
bool fitSwapchain(const Context& ctx, Viewer& v) {
  int w = 0, h = 0;
  glfwGetFramebufferSize(v.window, &w, &h);
  if (w == 0 || h == 0) return false; // minimised: no frame until restored
  if (!v.swapchainStale && v.swapchain.swapchain && v.swapchain.extent.width == uint32_t(w) &&
      v.swapchain.extent.height == uint32_t(h))
    return true;
  VK_CHECK(vkDeviceWaitIdle(ctx.device));
  createSwapchain(ctx, v.swapchain, v.surface, {uint32_t(w), uint32_t(h)}, v.vsync);
  destroyImage(ctx, v.depth);
  createDepth(ctx, v);
  if (v.overlay.renderPass) resizeOverlay(ctx, v.overlay, v.swapchain);
  v.swapchainStale = false;
  v.info.extent = v.swapchain.extent;
  v.info.presentMode = presentModeName(v.swapchain.presentMode);
  return true;
}

void createSlots(const Context& ctx, Viewer& v) {
  for (FrameSlot& f : v.slots) {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = ctx.commandPool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(ctx.device, &alloc, &f.cmd));
    VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fence.flags = VK_FENCE_CREATE_SIGNALED_BIT; // the first wait on a slot returns at once
    VK_CHECK(vkCreateFence(ctx.device, &fence, nullptr, &f.done));
    VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VK_CHECK(vkCreateSemaphore(ctx.device, &semaphore, nullptr, &f.acquired));
    createGpuTimer(ctx, f.timer, 8);
  }
}

// The scene's GPU side and the renderer's pipelines for the swapchain's format; made again
// when the tangents change (a new relief depth only remakes the normal maps).
void createSceneSide(const Context& ctx, Viewer& v, const PreparedScene& prepared) {
  EnvironmentGpu environment;
  createEnvironmentGpu(ctx, environment, prepared.environment);
  createSceneGpu(ctx, v.scene, prepared.scene, std::move(environment), v.state.reliefDepth, v.normalPass);
  createRenderer(ctx, v.renderer, v.scene, v.swapchain.format, v.depth.format, ctx.fillModeNonSolid);
}

void destroySceneSide(const Context& ctx, Viewer& v) {
  destroyRenderer(ctx, v.renderer);
  destroySceneGpu(ctx, v.scene);
}

void destroyViewer(const Context& ctx, Viewer& v) {
  if (ctx.device) vkDeviceWaitIdle(ctx.device);
  for (FrameSlot& f : v.slots) {
    destroyGpuTimer(ctx, f.timer);
    if (f.cmd) vkFreeCommandBuffers(ctx.device, ctx.commandPool, 1, &f.cmd);
    if (f.done) vkDestroyFence(ctx.device, f.done, nullptr);
    if (f.acquired) vkDestroySemaphore(ctx.device, f.acquired, nullptr);
    f = {};
  }
  destroyOverlay(ctx, v.overlay);
  destroySceneSide(ctx, v);
  destroyNormalMapPass(ctx, v.normalPass);
  destroyImage(ctx, v.depth);
  destroySwapchain(ctx, v.swapchain);
  if (v.surface) vkDestroySurfaceKHR(ctx.instance, v.surface, nullptr);
  v.surface = VK_NULL_HANDLE;
}

// --- a frame -----------------------------------------------------------------------------------

// Where a screenshot's pixels go: read after the frame's fence, written by the offscreen
// path's image writer.
struct Screenshot {
  std::string path;
  Buffer pixels;
  VkExtent2D extent{};
};

void recordFrame(const Context& ctx, Viewer& v, FrameSlot& f, uint32_t image, const std::vector<View>& views,
                 Screenshot* shot) {
  VkCommandBuffer cmd = f.cmd;
  VK_CHECK(vkResetCommandBuffer(cmd, 0));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
  resetGpuTimer(cmd, f.timer);
  const VkImage target = v.swapchain.images[image];
  // The acquire's semaphore is waited for at colour output: the transition waits there too.
  imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
               VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_NONE,
               VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
               VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT);
  // One depth image for both frames in flight: this frame's tests wait for the last frame's.
  const VkPipelineStageFlags2 depthStages =
      VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
  imageBarrier(cmd, v.depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
               VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, depthStages, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
               depthStages, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
  recordViews(cmd, ctx, v.renderer, v.scene, views, v.state.settings, target, v.swapchain.views[image], v.depth.image,
              v.depth.view, f.timer, v.slot);
  f.passNames.clear();
  for (const View& view : views) f.passNames.push_back(toString(view.mode));
  if (v.ui) {
    const uint32_t pass = timePassBegin(cmd, f.timer);
    recordOverlay(cmd, v.overlay, v.swapchain, image);
    timePassEnd(cmd, f.timer, pass);
    f.passNames.push_back("overlay");
  }
  if (shot) {
    imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                 VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                 VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {v.swapchain.extent.width, v.swapchain.extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, shot->pixels.buffer, 1, &region);
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    // Presentation needs no access mask: the semaphore it waits for makes the writes visible.
    imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                 VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE,
                 VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE);
  } else {
    imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                 VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                 VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE);
  }
  VK_CHECK(vkEndCommandBuffer(cmd));
}

void submitFrame(const Context& ctx, Viewer& v, FrameSlot& f, uint32_t image) {
  VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
  wait.semaphore = f.acquired;
  wait.stageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
  signal.semaphore = v.swapchain.rendered[image];
  signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
  VkCommandBufferSubmitInfo command{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
  command.commandBuffer = f.cmd;
  VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
  submit.waitSemaphoreInfoCount = 1;
  submit.pWaitSemaphoreInfos = &wait;
  submit.commandBufferInfoCount = 1;
  submit.pCommandBufferInfos = &command;
  submit.signalSemaphoreInfoCount = 1;
  submit.pSignalSemaphoreInfos = &signal;
  VK_CHECK(vkQueueSubmit2(ctx.queue, 1, &submit, f.done));
  f.submitted = true;

  VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  present.waitSemaphoreCount = 1;
  present.pWaitSemaphores = &v.swapchain.rendered[image];
  present.swapchainCount = 1;
  present.pSwapchains = &v.swapchain.swapchain;
  present.pImageIndices = &image;
  const VkResult r = vkQueuePresentKHR(ctx.queue, &present);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) v.swapchainStale = true;
  else VK_CHECK(r);
}

// The swapchain's bytes (BGRA or RGBA, sRGB-encoded) as the RGBA rows the image writer takes.
void writeScreenshot(const Context& ctx, const Screenshot& shot, VkFormat format) {
  invalidateBuffer(ctx, shot.pixels);
  std::vector<uint8_t> rgba(size_t(shot.extent.width) * shot.extent.height * 4);
  std::memcpy(rgba.data(), shot.pixels.mapped, rgba.size());
  const bool bgra = format == VK_FORMAT_B8G8R8A8_SRGB;
  for (size_t i = 0; i < rgba.size(); i += 4) {
    if (bgra) std::swap(rgba[i], rgba[i + 2]);
    rgba[i + 3] = 255; // what the window showed: opaque
  }
  encodeRgba8(shot.path, int(shot.extent.width), int(shot.extent.height), rgba.data())->commit();
  std::printf("wrote %s (%ux%u, the window's image)\n", std::filesystem::absolute(shot.path).string().c_str(),
              shot.extent.width, shot.extent.height);
}

// The views of the state's mode, or the last mode the scene could draw (with why in the panel).
std::vector<View> currentViews(const Context& ctx, Viewer& v, std::string& lastGood) {
  const bool relief = v.info.relief;
  try {
    auto views = viewsForMode(v.state.mode, v.swapchain.extent, relief);
    for (const View& view : views) checkModeSupported(ctx, v.scene, view.mode);
    lastGood = v.state.mode;
    return views;
  } catch (const std::exception& e) {
    v.state.status = e.what();
    v.state.mode = lastGood;
    return viewsForMode(lastGood, v.swapchain.extent, relief);
  }
}

// Heights, relief depth and camera as the offscreen command would have them for `o`.
PreparedScene loadWindowScene(const Context& ctx, const RenderOptions& o) {
  PreparedScene prepared = loadScene(o);
  autoHeights(ctx, prepared, o);
  return prepared;
}

void runLoop(const Context& ctx, Viewer& v, RenderOptions& o, PreparedScene& prepared, const WindowOptions& wo) {
  const ResizeAt resize = parseResizeAt(wo.resizeAt);
  std::string lastGoodMode = v.state.mode;
  Screenshot shot;
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  int frame = 0;
  while (!glfwWindowShouldClose(v.window) && (wo.frames == 0 || frame < wo.frames)) {
    glfwPollEvents();
    if (frame == resize.frame) {
      glfwSetWindowSize(v.window, int(resize.size.width), int(resize.size.height));
      // X servers resize asynchronously: a scripted resize waits (up to 5 s) until it happened.
      for (int i = 0; i < 100; ++i) {
        int w = 0, h = 0;
        glfwGetFramebufferSize(v.window, &w, &h);
        if (uint32_t(w) == resize.size.width && uint32_t(h) == resize.size.height) break;
        glfwWaitEventsTimeout(0.05);
      }
    }
    if (!fitSwapchain(ctx, v)) {
      glfwWaitEvents(); // minimised: sleep until something happens
      continue;
    }
    if (v.state.remakeNormals || v.state.reload) {
      // Nothing may sample the scene's textures while they are made again.
      VK_CHECK(vkDeviceWaitIdle(ctx.device));
      const auto t0 = std::chrono::steady_clock::now();
      if (v.state.reload) {
        // The scene is framed again: the camera and every other setting stay.
        const RenderSettings keep = v.state.settings;
        o.tangents = v.state.tangents;
        prepared = loadWindowScene(ctx, o);
        v.state.settings = keep;
        v.state.settings.seedFrame = o.tangents == "average";
        destroySceneSide(ctx, v);
        createSceneSide(ctx, v, prepared);
      } else {
        setReliefDepth(ctx, v.scene, prepared.scene, v.state.reliefDepth, v.normalPass);
      }
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (v.state.reload) std::printf("tangents %s: the scene made again in %.0f ms\n", o.tangents.c_str(), ms);
      else
        std::printf("relief depth %g: normal maps remade in %.0f ms (compute pass %.2f ms)\n", v.state.reliefDepth,
                    ms, v.scene.normalMapMs);
      v.state.remakeNormals = v.state.reload = false;
    } else if (v.state.reliefDepth != v.scene.reliefDepth) {
      setReliefDepth(ctx, v.scene, prepared.scene, v.state.reliefDepth, v.normalPass); // no normal maps to remake
    }

    FrameSlot& f = v.slots[v.slot];
    VK_CHECK(vkWaitForFences(ctx.device, 1, &f.done, VK_TRUE, UINT64_MAX));
    if (f.submitted) {
      // This slot's last frame has finished: its timestamps are there without waiting.
      const auto ms = readGpuTimes(ctx, f.timer);
      v.info.passMs.clear();
      for (size_t i = 0; i < f.passNames.size() && i < ms.size(); ++i) v.info.passMs.push_back({f.passNames[i], ms[i]});
    }
    uint32_t image = 0;
    VkResult r = vkAcquireNextImageKHR(ctx.device, v.swapchain.swapchain, UINT64_MAX, f.acquired, VK_NULL_HANDLE, &image);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
      v.swapchainStale = true;
      continue;
    }
    if (r == VK_SUBOPTIMAL_KHR) v.swapchainStale = true; // this frame still presents; the next gets a new swapchain
    else VK_CHECK(r);

    const bool finalFrame = wo.frames > 0 && frame + 1 == wo.frames;
    const bool wantShot = v.state.screenshot || (finalFrame && !wo.screenshot.empty());
    if (wantShot && !v.swapchain.copyable)
      throw std::runtime_error("--window: this display's swapchain images cannot be copied, so no screenshot");
    std::vector<View> views = currentViews(ctx, v, lastGoodMode);
    if (v.ui) {
      beginOverlayFrame();
      if (v.state.showPanel) drawPanel(v.state, v.info);
      if (v.state.settings.debug == DebugChannel::None) drawViewLabels(views);
      ImGui::Render();
    }
    if (wantShot) {
      // The key's screenshots are numbered in the current folder; a scripted run's has its name.
      shot.path = finalFrame && !wo.screenshot.empty() ? wo.screenshot
                                                       : "vkdemo-window-" + std::to_string(v.screenshots++) + ".png";
      shot.extent = v.swapchain.extent;
      createBuffer(ctx, shot.pixels, VkDeviceSize(shot.extent.width) * shot.extent.height * 4,
                   VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback);
    }
    VK_CHECK(vkResetFences(ctx.device, 1, &f.done));
    recordFrame(ctx, v, f, image, views, wantShot ? &shot : nullptr);
    submitFrame(ctx, v, f, image);
    if (wantShot) {
      VK_CHECK(vkWaitForFences(ctx.device, 1, &f.done, VK_TRUE, UINT64_MAX));
      writeScreenshot(ctx, shot, v.swapchain.format);
      destroyBuffer(ctx, shot.pixels);
      v.state.screenshot = false;
    }
    v.slot = (v.slot + 1) % kFramesInFlight;
    ++frame;
    const auto now = std::chrono::steady_clock::now();
    v.info.frameMs = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
  }
  destroyBuffer(ctx, shot.pixels);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("closed after %d frames, %.1f frames/s; GPU time per pass of the last finished frame:", frame,
              seconds > 0.0 ? frame / seconds : 0.0);
  for (const auto& [name, ms] : v.info.passMs) std::printf(" %s %.2f ms,", name.c_str(), ms);
  std::printf(" on %s, %s\n", ctx.deviceName.c_str(), v.info.presentMode.c_str());
}

} // namespace

void runWindow(RenderOptions o, const WindowOptions& wo) {
  uint32_t width = 0, height = 0;
  resolveRenderOptions(o, width, height);
  parseResizeAt(wo.resizeAt); // its message before a window opens
  if (!wo.screenshot.empty()) checkOutputPath(wo.screenshot);
  GlfwLibrary glfw;
  if (!glfwVulkanSupported()) throw std::runtime_error("--window: GLFW found no Vulkan loader that can present to this display");
  uint32_t extensionCount = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&extensionCount);
  if (!extensions) throw std::runtime_error("--window: Vulkan cannot present to this display (" + lastGlfwError + ")");

  PreparedScene prepared = loadScene(o);
  const bool relief = sceneHasRelief(prepared.scene, o);
  checkReliefAvailable(viewsForMode(o.mode, {width, height}, relief), relief, o);

  ContextOptions windowNeeds;
  windowNeeds.instanceExtensions.assign(extensions, extensions + extensionCount);
  windowNeeds.deviceExtensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  windowNeeds.canPresent = [](VkInstance instance, VkPhysicalDevice device, uint32_t family) {
    return glfwGetPhysicalDevicePresentationSupport(instance, device, family) == GLFW_TRUE;
  };
  GpuSession session(o.device, !o.noTessellation, windowNeeds);
  Context& ctx = session.ctx();
  autoHeights(ctx, prepared, o);

  Viewer v;
  v.vsync = !wo.noVsync;
  v.ui = !wo.noUi;
  v.state.mode = o.mode;
  v.state.settings = renderSettings(o, prepared);
  v.state.reliefDepth = prepared.reliefDepth;
  v.state.tangents = o.tangents;
  v.info.device = ctx.deviceName;
  v.info.wireframe = ctx.fillModeNonSolid;
  v.info.model = !o.model.empty();
  v.info.relief = relief;
  v.info.tessellation = ctx.tessellation;
  for (const SceneObject& obj : prepared.scene.objects)
    v.info.depthRemakesNormals = v.info.depthRemakesNormals || prepared.scene.materials[size_t(obj.material)].normalFromHeight;
  const float radius = sceneBounds(prepared.scene).radius();
  v.info.depthRange[0] = 1e-3f * radius;
  v.info.depthRange[1] = 0.25f * radius;
  {
    ScopeExit releaseViewer([&] {
      destroyViewer(ctx, v);
      if (v.window) glfwDestroyWindow(v.window);
    });
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    v.window = glfwCreateWindow(int(width), int(height), "vkdemo", nullptr, nullptr);
    if (!v.window) throw std::runtime_error("--window: cannot open a window (" + lastGlfwError + ")");
    glfwSetWindowUserPointer(v.window, &v);
    glfwSetKeyCallback(v.window, onKey);
    glfwSetMouseButtonCallback(v.window, onMouseButton);
    glfwSetCursorPosCallback(v.window, onCursor);
    glfwSetScrollCallback(v.window, onScroll);
    VK_CHECK(glfwCreateWindowSurface(ctx.instance, v.window, nullptr, &v.surface));
    if (!fitSwapchain(ctx, v)) throw std::runtime_error("--window: the window opened without an area");
    createNormalMapPass(ctx, v.normalPass);
    createSceneSide(ctx, v, prepared);
    // The first mode must work (--no-tessellation with displacement ...); later ones fall back.
    for (const View& view : viewsForMode(o.mode, v.swapchain.extent, relief)) checkModeSupported(ctx, v.scene, view.mode);
    createSlots(ctx, v);
    if (v.ui) createOverlay(ctx, v.overlay, v.window, v.swapchain, kFramesInFlight);
    runLoop(ctx, v, o, prepared, wo);
  }
  session.finish();
}

} // namespace vkdemo
