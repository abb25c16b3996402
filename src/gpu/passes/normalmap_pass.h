// The compute pass that turns a height field into an encoded normal map (normalmap.comp.glsl).
#pragma once
#include "core/maps/heightfield.h"
#include "gpu/descriptors.h"
#include "gpu/resources.h"
#include "shared.h"

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <tuple>

namespace vkdemo {

struct NormalMapPass {
  VkShaderModule module = VK_NULL_HANDLE;
  DescriptorSetLayout setLayout;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  // One pipeline per (filter, wrap, encoding, width a multiple of 4), created on first use.
  std::map<std::tuple<GradientFilter, Wrap, Encoding, bool>, VkPipeline> pipelines;
  // The texel-buffer views each descriptor set reads and writes through (freeNormalMapSet).
  std::map<VkDescriptorSet, std::array<VkBufferView, 4>> views;
};

// Usage flags the band buffers need: the shader reads heights through uniform texel buffers and
// writes normals through storage texel buffers (views over the buffers, no copies).
constexpr VkBufferUsageFlags kNormalMapHeightsUsage = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
constexpr VkBufferUsageFlags kNormalMapNormalsUsage = VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT;

void createNormalMapPass(const Context& ctx, NormalMapPass& pass);
void destroyNormalMapPass(const Context& ctx, NormalMapPass& pass);

// `aligned`: the width is a multiple of 4, so the shader reads and writes whole vec4s.
VkPipeline normalMapPipeline(const Context& ctx, NormalMapPass& pass, GradientFilter filter, Wrap wrap,
                             Encoding encoding, bool aligned);
// `heights` and `normals`: created with kNormalMapHeightsUsage / kNormalMapNormalsUsage, at least
// 16 bytes each, at most maxTexelBufferElements × 4 bytes. Free the set with freeNormalMapSet.
VkDescriptorSet allocateNormalMapSet(const Context& ctx, NormalMapPass& pass, const Buffer& heights,
                                     const Buffer& normals);
void freeNormalMapSet(const Context& ctx, NormalMapPass& pass, VkDescriptorSet set);

// Records one dispatch over a band of `rows` output rows. `heights` holds rows + 2·NORMALMAP_HALO
// rows (fillHeightBand); `normals` receives rows·width texels in `encoding`'s layout.
void recordNormalMap(VkCommandBuffer cmd, const Context& ctx, NormalMapPass& pass, VkDescriptorSet set,
                     uint32_t width, uint32_t rows, const NormalMapSettings& settings, Encoding encoding);

// Copies rows [row0 − HALO, row1 + HALO) of the field into `dst`, resolving edges with `wrap`.
void fillHeightBand(const HeightField& field, int row0, int row1, Wrap wrap, float* dst);

struct NormalMapStats {
  double kernelMs = 0; // GPU time of the dispatches (timestamp queries), all bands
  double uploadMs = 0; // host: filling the height bands
  // Host: making each band's output visible to the host (vkInvalidateMappedMemoryRanges), all
  // bands. Empty when the readback memory is host-coherent: nothing is copied or invalidated, the
  // sink reads the mapped band in place, so reading it is part of the sink's own time.
  std::optional<double> invalidateMs;
  int bands = 0;
};

// Band buffers hold 16 MiB unless a caller asks otherwise: reused band buffers stay mapped and
// warm, where one image-sized buffer costs a first-touch page fault per 4 KiB (measured:
// docs/normal-maps.md, "Band buffers").
constexpr size_t kNormalMapBandBytes = size_t(16) << 20;
// Bytes per texel of a band's heights with the halo rows above and below its one row of output:
// a row of the image needs this many times its width in one band buffer.
constexpr size_t kNormalMapRowBytesPerTexel = sizeof(float) * (1 + 2 * NORMALMAP_HALO);

// The most bytes a band buffer may hold: `maxBandBytes` (0: kNormalMapBandBytes), never more than
// the device's maxTexelBufferElements 4-byte words, in whole 16-byte elements.
size_t normalMapBandLimit(const Context& ctx, size_t maxBandBytes = 0);
// The widest image whose bands fit `bandLimit` bytes: one row of heights with its halo, and one
// row of `encoding` texels (never the larger: at most 16 bytes a texel against 20).
int normalMapMaxWidth(size_t bandLimit, Encoding encoding);

// Whole image, band by band so that any height fits the device's buffer limits: each band is
// computed and handed to `sink(row0, row1, texels)` before the next starts; memory stays at
// the field plus two band buffers. `maxBandBytes` bounds each band buffer (normalMapBandLimit);
// tests change it to exercise banding. Throws when the image is wider than normalMapMaxWidth.
NormalMapStats computeNormalMapGpu(const Context& ctx, NormalMapPass& pass, const HeightField& field,
                                   const NormalMapSettings& settings, Encoding encoding,
                                   const std::function<void(int, int, const void*)>& sink,
                                   size_t maxBandBytes = 0);

} // namespace vkdemo
