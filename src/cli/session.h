// What every command that touches the GPU shares: the device options, the context, and the
// rule that a run with validation on fails when the layer reported an error.
#pragma once
#include "gpu/context.h"

#include <CLI/CLI.hpp>

namespace vkdemo {

struct DeviceOptions {
  bool validate = false;
  int device = -1;
};

void addDeviceOptions(CLI::App& app, DeviceOptions& options);

// --size WxH against what the device can render (gpu's maxOffscreenExtent); throws naming --size.
void checkSizeOnDevice(const Context& ctx, uint32_t width, uint32_t height);

class GpuSession {
public:
  // `base`: what a window adds (extensions, presentation); the device options fill the rest.
  explicit GpuSession(const DeviceOptions& options, bool wantTessellation = true, ContextOptions base = {});
  ~GpuSession();
  GpuSession(const GpuSession&) = delete;
  GpuSession& operator=(const GpuSession&) = delete;
  Context& ctx() { return ctx_; }
  // Ends the session: destroys the device and instance first, so that objects left alive and
  // errors at destruction are reported too, then throws if the validation layer reported any error.
  void finish();

private:
  Context ctx_;
  bool finished_ = false;
};

} // namespace vkdemo
