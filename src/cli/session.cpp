#include "cli/session.h"

#include "cli/option_checks.h"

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

GpuSession::GpuSession(const DeviceOptions& options, bool wantTessellation, ContextOptions base) {
  ContextOptions o = std::move(base);
  o.validate = options.validate;
  o.deviceIndex = options.device;
  o.wantTessellation = wantTessellation;
  try {
    createContext(ctx_, o);
  } catch (...) {
    destroyContext(ctx_);
    throw;
  }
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
