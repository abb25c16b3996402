#include "gpu/passes/normalmap_pass.h"

#include "core/io/image_io.h"
#include "core/io/scope_exit.h"
#include "shared.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <utility>

namespace vkdemo {
namespace {

int filterId(GradientFilter f) {
  switch (f) {
  case GradientFilter::Central: return FILTER_CENTRAL;
  case GradientFilter::Central4: return FILTER_CENTRAL4;
  case GradientFilter::Sobel: return FILTER_SOBEL;
  case GradientFilter::Scharr: return FILTER_SCHARR;
  }
  return 0;
}

int wrapId(Wrap w) {
  switch (w) {
  case Wrap::Repeat: return WRAP_REPEAT;
  case Wrap::Clamp: return WRAP_CLAMP;
  case Wrap::Mirror: return WRAP_MIRROR;
  }
  return 0;
}

int outputId(Encoding e) {
  switch (e) {
  case Encoding::Unorm8: return OUTPUT_RGBA8;
  case Encoding::Unorm16: return OUTPUT_RGBA16;
  case Encoding::Float32: return OUTPUT_RGBA32F;
  }
  return 0;
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

// Descriptor sets that may be alive at once (each computeNormalMapGpu holds one).
constexpr uint32_t kNormalMapSetsInFlight = 8;

void createNormalMapPass(const Context& ctx, NormalMapPass& pass) {
  pass.module = loadShader(ctx, "normalmap.comp");
  const VkShaderStageFlags compute = VK_SHADER_STAGE_COMPUTE_BIT;
  createDescriptorSetLayout(ctx, pass.setLayout,
                            {{NORMALMAP_BINDING_HEIGHTS4, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, compute, nullptr},
                             {NORMALMAP_BINDING_HEIGHTS, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, compute, nullptr},
                             {NORMALMAP_BINDING_NORMALS4, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, 1, compute, nullptr},
                             {NORMALMAP_BINDING_NORMALS, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, 1, compute, nullptr}});
  pass.layout = createPipelineLayout(ctx, &pass.setLayout.layout, 1, {compute, 0, sizeof(shader::NormalMapParams)});
  pass.pool = createDescriptorPool(ctx, pass.setLayout, kNormalMapSetsInFlight, true);
}

void destroyNormalMapPass(const Context& ctx, NormalMapPass& pass) {
  for (auto& [key, pipeline] : pass.pipelines) vkDestroyPipeline(ctx.device, pipeline, nullptr);
  for (auto& [set, views] : pass.views)
    for (VkBufferView view : views) vkDestroyBufferView(ctx.device, view, nullptr);
  vkDestroyDescriptorPool(ctx.device, pass.pool, nullptr);
  vkDestroyPipelineLayout(ctx.device, pass.layout, nullptr);
  destroyDescriptorSetLayout(ctx, pass.setLayout);
  vkDestroyShaderModule(ctx.device, pass.module, nullptr);
  pass = {};
}

VkPipeline normalMapPipeline(const Context& ctx, NormalMapPass& pass, GradientFilter filter, Wrap wrap,
                             Encoding encoding, bool aligned) {
  auto key = std::make_tuple(filter, wrap, encoding, aligned);
  if (auto it = pass.pipelines.find(key); it != pass.pipelines.end()) return it->second;
  int32_t constants[4] = {filterId(filter), wrapId(wrap), outputId(encoding), aligned ? 1 : 0};
  VkSpecializationMapEntry entries[4] = {{0, 0, 4}, {1, 4, 4}, {2, 8, 4}, {3, 12, 4}};
  VkSpecializationInfo spec{4, entries, sizeof(constants), constants};
  VkPipeline pipeline = createComputePipeline(ctx, pass.module, pass.layout, &spec);
  pass.pipelines[key] = pipeline;
  return pipeline;
}

VkDescriptorSet allocateNormalMapSet(const Context& ctx, NormalMapPass& pass, const Buffer& heights,
                                     const Buffer& normals) {
  // Views of whole elements: 16-byte ones for the aligned path, 4-byte ones for the other.
  struct ViewSpec {
    uint32_t binding;
    VkDescriptorType type;
    const Buffer* buffer;
    VkFormat format;
    VkDeviceSize elementBytes;
  };
  const ViewSpec specs[4] = {
      {NORMALMAP_BINDING_HEIGHTS4, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, &heights, VK_FORMAT_R32G32B32A32_SFLOAT, 16},
      {NORMALMAP_BINDING_HEIGHTS, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, &heights, VK_FORMAT_R32_SFLOAT, 4},
      {NORMALMAP_BINDING_NORMALS4, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, &normals, VK_FORMAT_R32G32B32A32_UINT, 16},
      {NORMALMAP_BINDING_NORMALS, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, &normals, VK_FORMAT_R32_UINT, 4},
  };
  // Checked before anything is allocated, so that a buffer outside the limits leaks nothing.
  for (const ViewSpec& v : specs) {
    VkDeviceSize elements = v.buffer->size / v.elementBytes;
    if (elements == 0 || elements > ctx.properties.limits.maxTexelBufferElements)
      throw std::runtime_error("normal-map buffer of " + std::to_string(v.buffer->size) +
                               " bytes: outside the device's texel buffer limits");
  }
  VkDescriptorSet set = allocateDescriptorSet(ctx, pass.pool, pass.setLayout);
  // Views are recorded as they are made: if one fails, destroyNormalMapPass still destroys the others.
  std::array<VkBufferView, 4>& views = pass.views[set];
  views.fill(VK_NULL_HANDLE);
  std::vector<DescriptorInfo> infos;
  for (int i = 0; i < 4; ++i) {
    const ViewSpec& v = specs[i];
    VkBufferViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    viewInfo.buffer = v.buffer->buffer;
    viewInfo.format = v.format;
    viewInfo.range = v.buffer->size / v.elementBytes * v.elementBytes;
    VK_CHECK(vkCreateBufferView(ctx.device, &viewInfo, nullptr, &views[i]));
    infos.emplace_back(views[i]);
  }
  writeDescriptorSet(ctx, pass.setLayout, set, infos);
  return set;
}

void freeNormalMapSet(const Context& ctx, NormalMapPass& pass, VkDescriptorSet set) {
  VK_CHECK(vkFreeDescriptorSets(ctx.device, pass.pool, 1, &set));
  if (auto it = pass.views.find(set); it != pass.views.end()) {
    for (VkBufferView view : it->second) vkDestroyBufferView(ctx.device, view, nullptr);
    pass.views.erase(it);
  }
}

void recordNormalMap(VkCommandBuffer cmd, const Context& ctx, NormalMapPass& pass, VkDescriptorSet set,
                     uint32_t width, uint32_t rows, const NormalMapSettings& settings, Encoding encoding) {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE,
                    normalMapPipeline(ctx, pass, settings.filter, settings.wrap, encoding, width % 4 == 0));
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pass.layout, 0, 1, &set, 0, nullptr);
  shader::NormalMapParams params{width, rows, settings.strength,
                                 settings.convention == Convention::DirectX ? -1.0f : 1.0f};
  vkCmdPushConstants(cmd, pass.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(params), &params);
  const uint32_t groupColumns = NORMALMAP_GROUP_X * NORMALMAP_COLUMNS;
  vkCmdDispatch(cmd, (width + groupColumns - 1) / groupColumns, (rows + NORMALMAP_ROWS - 1) / NORMALMAP_ROWS, 1);
}

void fillHeightBand(const HeightField& field, int row0, int row1, Wrap wrap, float* dst) {
  for (int y = row0 - NORMALMAP_HALO; y < row1 + NORMALMAP_HALO; ++y) {
    int src = wrapIndex(y, field.height, wrap);
    std::memcpy(dst, field.h.data() + size_t(src) * field.width, size_t(field.width) * sizeof(float));
    dst += field.width;
  }
}

size_t normalMapBandLimit(const Context& ctx, size_t maxBandBytes) {
  // The 4-byte views bound a band: at most maxTexelBufferElements words in either buffer. Whole
  // 16-byte elements, so that rounding a buffer up to one (below) never passes the limit.
  size_t limit = std::min<size_t>(maxBandBytes ? maxBandBytes : kNormalMapBandBytes,
                                  size_t(ctx.properties.limits.maxTexelBufferElements) * 4);
  return limit / 16 * 16;
}

int normalMapMaxWidth(size_t bandLimit, Encoding encoding) {
  return int(std::min(bandLimit / kNormalMapRowBytesPerTexel, bandLimit / bytesPerTexel(encoding)));
}

NormalMapStats computeNormalMapGpu(const Context& ctx, NormalMapPass& pass, const HeightField& field,
                                   const NormalMapSettings& settings, Encoding encoding,
                                   const std::function<void(int, int, const void*)>& sink, size_t maxBandBytes) {
  const size_t limit = normalMapBandLimit(ctx, maxBandBytes);
  if (field.width > normalMapMaxWidth(limit, encoding))
    throw InputError("image is " + std::to_string(field.width) + " texels wide: one row with its halo exceeds a " +
                             std::to_string(limit) + "-byte band (at most " +
                             std::to_string(normalMapMaxWidth(limit, encoding)) + " texels wide)");
  const size_t outRowBytes = size_t(field.width) * bytesPerTexel(encoding);
  const size_t inRowBytes = size_t(field.width) * sizeof(float);
  // Rows a band can hold: the output band and the input band with its halo must each fit.
  size_t bandRows = std::min(limit / outRowBytes, limit / inRowBytes - 2 * NORMALMAP_HALO);
  bandRows = std::min<size_t>(bandRows, field.height);
  bandRows = std::min<size_t>(bandRows, size_t(ctx.properties.limits.maxComputeWorkGroupCount[1]) * NORMALMAP_ROWS);

  Buffer heights, normals;
  GpuTimer timer;
  VkDescriptorSet set = VK_NULL_HANDLE;
  // Declared before anything is created: whatever exists when the function leaves is released,
  // in reverse order (destroying a handle never created is a no-op).
  ScopeExit release([&] {
    if (set != VK_NULL_HANDLE) freeNormalMapSet(ctx, pass, set);
    destroyGpuTimer(ctx, timer);
    destroyBuffer(ctx, normals);
    destroyBuffer(ctx, heights);
  });
  // Rounded up to whole 16-byte elements so that the vec4 views are never empty (a 1×1 image).
  auto padded = [](size_t bytes) { return (bytes + 15) / 16 * 16; };
  createBuffer(ctx, heights, padded((bandRows + 2 * NORMALMAP_HALO) * inRowBytes), kNormalMapHeightsUsage,
               MemoryUse::Upload);
  createBuffer(ctx, normals, padded(bandRows * outRowBytes), kNormalMapNormalsUsage, MemoryUse::Readback);
  createGpuTimer(ctx, timer, 1);
  set = allocateNormalMapSet(ctx, pass, heights, normals);
  // Host-coherent readback memory needs no invalidation: the sink reads the mapped band in place.
  const bool coherent = normals.memoryFlags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  NormalMapStats stats;
  if (!coherent) stats.invalidateMs = 0.0;
  for (int row0 = 0; row0 < field.height; row0 += int(bandRows)) {
    int row1 = std::min(field.height, row0 + int(bandRows));
    auto t0 = std::chrono::steady_clock::now();
    fillHeightBand(field, row0, row1, settings.wrap, static_cast<float*>(heights.mapped));
    flushBuffer(ctx, heights);
    stats.uploadMs += msSince(t0);

    VkCommandBuffer cmd = beginOneShot(ctx);
    resetGpuTimer(cmd, timer);
    uint32_t t = timePassBegin(cmd, timer);
    recordNormalMap(cmd, ctx, pass, set, field.width, row1 - row0, settings, encoding);
    timePassEnd(cmd, timer, t);
    // Make the shader's writes visible to the host's reads of the mapped buffer.
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    submitAndWait(ctx, cmd);
    stats.kernelMs += readGpuTimes(ctx, timer)[0];

    if (!coherent) {
      t0 = std::chrono::steady_clock::now();
      invalidateBuffer(ctx, normals);
      *stats.invalidateMs += msSince(t0);
    }
    sink(row0, row1, normals.mapped);
    stats.bands++;
  }
  return stats;
}

} // namespace vkdemo
