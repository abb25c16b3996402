#include "cli/session.h"

#include "cli/option_checks.h"
#include "core/io/scope_exit.h"
#include "gpu/offscreen.h"

#include <stdexcept>
#include <string>

namespace vkdemo {

void addDeviceOptions(CLI::App& app, DeviceOptions& options) {
  app.add_flag("--validate", options.validate,
               "Enable VK_LAYER_KHRONOS_validation (with synchronisation validation); any error fails the run. "
               "Also on when VKDEMO_VALIDATE=1.");
  app.add_option("--device", options.device, "Vulkan device index from 'vkdemo devices' (default: prefer a discrete GPU)")
      ->check(numberIn({0, 2147483647, false, false, true}));
}

void checkSizeOnDevice(const Context& ctx, uint32_t width, uint32_t height) {
  const VkExtent2D most = maxOffscreenExtent(ctx);
  if (width > most.width || height > most.height)
    throw std::runtime_error("--size " + std::to_string(width) + "x" + std::to_string(height) +
                             ": beyond the device's limit of " + std::to_string(most.width) + "x" +
                             std::to_string(most.height));
}

GpuSession::GpuSession(const DeviceOptions& options, bool wantTessellation, ContextOptions base) {
  ContextOptions o = std::move(base);
  o.validate = options.validate;
  o.deviceIndex = options.device;
  o.wantTessellation = wantTessellation;
  ScopeExit onFailure([&] { destroyContext(ctx_); }); // it accepts a context made part-way
  try {
    createContext(ctx_, o);
  } catch (const NoSuchDeviceError& e) {
    throw std::runtime_error("--device " + std::to_string(e.index) + ": there are only " + std::to_string(e.count) +
                             " devices (see 'vkdemo devices')");
  }
  onFailure.dismiss();
}

GpuSession::~GpuSession() {
  if (!finished_) destroyContext(ctx_);
}

void GpuSession::finish() {
  destroyContext(ctx_);
  finished_ = true;
  if (int n = ctx_.validationErrors.load(); n > 0)
    throw std::runtime_error("the validation layer reported " + std::to_string(n) + " error(s) (printed above)");
}

} // namespace vkdemo
