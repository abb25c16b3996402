#include "gpu/render/renderer.h"

#include "core/io/scope_exit.h"
#include "gpu/passes/mips.h"
#include "shared.h"

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cstddef>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <tuple>
#include <utility>
#include <stdexcept>

namespace vkdemo {

static_assert(int(RenderMode::Diffuse) == MODE_DIFFUSE && int(RenderMode::Normal) == MODE_NORMAL &&
                  int(RenderMode::Bump) == MODE_BUMP && int(RenderMode::Parallax) == MODE_PARALLAX &&
                  int(RenderMode::Steep) == MODE_STEEP && int(RenderMode::Pom) == MODE_POM &&
                  int(RenderMode::Displacement) == MODE_DISPLACEMENT,
              "RenderMode's order is the shaders' MODE_*");
static_assert(int(DebugChannel::None) == DEBUG_NONE && int(DebugChannel::Normal) == DEBUG_NORMAL &&
                  int(DebugChannel::GeometryNormal) == DEBUG_GEOMETRY_NORMAL && int(DebugChannel::Tangent) == DEBUG_TANGENT &&
                  int(DebugChannel::Bitangent) == DEBUG_BITANGENT && int(DebugChannel::Uv) == DEBUG_UV &&
                  int(DebugChannel::NormalTexture) == DEBUG_NORMAL_TEXTURE && int(DebugChannel::Height) == DEBUG_HEIGHT &&
                  int(DebugChannel::Handedness) == DEBUG_HANDEDNESS,
              "DebugChannel's order is the shaders' DEBUG_*");

namespace {

void uploadMesh(const Context& ctx, GpuMesh& gpu, const Mesh& mesh) {
  size_t vbytes = mesh.vertices.size() * sizeof(Vertex), ibytes = mesh.indices.size() * sizeof(uint32_t);
  createBuffer(ctx, gpu.vertices, vbytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryUse::Upload);
  createBuffer(ctx, gpu.indices, ibytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, MemoryUse::Upload);
  std::memcpy(gpu.vertices.mapped, mesh.vertices.data(), vbytes);
  std::memcpy(gpu.indices.mapped, mesh.indices.data(), ibytes);
  flushBuffer(ctx, gpu.vertices);
  flushBuffer(ctx, gpu.indices);
  gpu.indexCount = static_cast<uint32_t>(mesh.indices.size());
}

// Every stage of the scene pipelines: the tessellation stages exist only where the device has them.
VkShaderStageFlags sceneStages(const Context& ctx) {
  return VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT |
         (ctx.tessellation ? VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT | VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT : 0);
}

VkPipelineStageFlags2 textureReaders(const Context& ctx) {
  return VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT |
         (ctx.tessellation ? VK_PIPELINE_STAGE_2_TESSELLATION_EVALUATION_SHADER_BIT : VK_PIPELINE_STAGE_2_NONE);
}

// Steep, POM and their shadows divide by the view (or light) direction's cosine to the normal;
// clamping it caps a ray's texture shift at D / 0.12 (about 8 D) at grazing angles.
constexpr float kMinViewCosine = 0.12f;

// shared.h's blocks as GLSL lays them out (std140 uniforms, std430 push constants).
static_assert(offsetof(shader::FrameUniforms, reliefDepth) == 76 && offsetof(shader::FrameUniforms, minViewCosine) == 92 &&
              offsetof(shader::FrameUniforms, environmentIntensity) == 108 &&
              offsetof(shader::FrameUniforms, viewport) == 144 && sizeof(shader::FrameUniforms) == 160);
static_assert(offsetof(shader::MaterialUniforms, metallicFactor) == 28 &&
              offsetof(shader::MaterialUniforms, heightTexCoord) == 76 && sizeof(shader::MaterialUniforms) == 80);
static_assert(offsetof(shader::DrawConstants, worldPerUv) == 112 && sizeof(shader::DrawConstants) == 120);

shader::FrameUniforms frameUniforms(const RenderSettings& s, float reliefDepth, VkExtent2D viewSize, float maxLevel) {
  shader::FrameUniforms u{};
  u.viewProj = viewProjection(s.view, float(viewSize.width) / float(viewSize.height));
  u.cameraPos = cameraPosition(s.view);
  u.reliefDepth = reliefDepth;
  u.lightDir = directionFromAngles(s.view.light.x, s.view.light.y);
  u.minViewCosine = kMinViewCosine;
  u.lightIlluminance = glm::vec3(s.lightIntensity);
  u.environmentIntensity = s.environmentIntensity;
  u.minLayers = s.layers.x;
  u.maxLayers = s.layers.y;
  u.shadows = s.shadows;
  u.specularAntiAliasing = s.specularAntiAliasing;
  u.tessLevel = s.tessLevel;
  u.edgePx = s.edgePx;
  u.maxTessLevel = maxLevel;
  u.pixelSize = 2.0f * std::tan(glm::radians(s.view.fovYDeg) * 0.5f) / float(viewSize.height);
  u.viewport = glm::vec2(float(viewSize.width), float(viewSize.height));
  u.debugChannel = uint32_t(s.debug);
  u.seedFrame = s.seedFrame;
  return u;
}

// R16_UNORM keeps the heights' 16 bits, but linear filtering and blits of it are optional in
// Vulkan; R16_SFLOAT has both everywhere (and 11 bits of mantissa, enough for a fallback).
VkFormat heightTextureFormat(const Context& ctx) {
  const VkFormatFeatureFlags needed = VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT | VK_FORMAT_FEATURE_BLIT_SRC_BIT |
                                      VK_FORMAT_FEATURE_BLIT_DST_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
  return formatSupports(ctx, VK_FORMAT_R16_UNORM, needed) ? VK_FORMAT_R16_UNORM : VK_FORMAT_R16_SFLOAT;
}

// 16-bit colour textures (normal maps above all) keep their precision where the device can
// filter and blit them; otherwise they are reduced to 8 bits.
bool canUse16BitColour(const Context& ctx) {
  const VkFormatFeatureFlags needed = VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT | VK_FORMAT_FEATURE_BLIT_SRC_BIT |
                                      VK_FORMAT_FEATURE_BLIT_DST_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
  return formatSupports(ctx, VK_FORMAT_R16G16B16A16_UNORM, needed);
}

VkSamplerAddressMode addressMode(Wrap3D w) {
  switch (w) {
  case Wrap3D::ClampToEdge: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  case Wrap3D::MirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
  default: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
  }
}

VkSampler createSampler(const Context& ctx, const SceneSampler& s) {
  VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  info.magFilter = s.mag == TexFilter::Nearest ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
  info.minFilter = s.min == TexFilter::Nearest ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
  info.mipmapMode = s.mipmap == TexFilter::Nearest ? VK_SAMPLER_MIPMAP_MODE_NEAREST : VK_SAMPLER_MIPMAP_MODE_LINEAR;
  info.addressModeU = addressMode(s.wrapS);
  info.addressModeV = addressMode(s.wrapT);
  info.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  // A minification filter without mip-mapping reads level 0 only.
  info.maxLod = s.useMipmaps ? VK_LOD_CLAMP_NONE : 0.0f;
  // No anisotropic filtering: on lavapipe it made POM 8x slower and left speckles of wrong
  // texels on steep relief; trilinear keeps every device's images alike for the golden tests.
  VkSampler sampler;
  VK_CHECK(vkCreateSampler(ctx.device, &info, nullptr, &sampler));
  return sampler;
}

// What createSceneGpu needs only while it uploads; released on every path, errors included.
struct SceneStaging {
  const Context& ctx;
  std::vector<Buffer> buffers;
  GpuTimer timer;
  MipGenerator mips;
  ~SceneStaging() {
    destroyMipGenerator(ctx, mips);
    destroyGpuTimer(ctx, timer);
    for (Buffer& b : buffers) destroyBuffer(ctx, b);
  }
  Buffer& add(size_t bytes) {
    buffers.emplace_back();
    createBuffer(ctx, buffers.back(), bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload);
    return buffers.back();
  }
};

// A texture to make: which image, how its texels are read, and how its mips are made.
struct TextureKey {
  int image;
  bool srgb;
  MipContent content = MipContent::Values;
  auto operator<=>(const TextureKey&) const = default;
};

// The normal map of heights `img` at `strength` into `dst` (RGBA8, row 0 at the top), by the
// compute pass; returns its GPU time.
double normalsFromHeights(const Context& ctx, NormalMapPass& pass, const SceneImage& img, float strength, uint8_t* dst) {
  HeightField field{img.width, img.height, 32, img.grey};
  NormalMapSettings settings;
  settings.strength = strength;
  settings.filter = GradientFilter::Central4; // float heights: the most accurate kernel
  settings.wrap = Wrap::Repeat;               // relief textures tile
  NormalMapStats stats = computeNormalMapGpu(ctx, pass, field, settings, Encoding::Unorm8,
                                             [&](int row0, int row1, const void* texels) {
                                               std::memcpy(dst + size_t(row0) * size_t(img.width) * 4, texels,
                                                           size_t(row1 - row0) * size_t(img.width) * 4);
                                             });
  return stats.kernelMs;
}

// Default textures: white (base colour, metal-roughness, occlusion, emissive multiply their
// factors by 1), the flat normal (SPEC.md §1: exactly (128, 128, 255)) and h = 1 (no relief).
enum DefaultTexture { kWhite, kFlatNormal, kFlatHeight, kDefaultCount };

void fillScene(const Context& ctx, SceneGpu& gpu, const Scene& scene, float reliefDepth, NormalMapPass& normalPass) {
  gpu.reliefDepth = reliefDepth;
  if (scene.objects.empty()) throw std::runtime_error("the scene has nothing to draw");
  gpu.bounds = sceneBounds(scene);

  for (const SceneObject& object : scene.objects) {
    GpuMesh m;
    uploadMesh(ctx, m, object.mesh);
    m.model = object.model;
    m.material = object.material;
    const SceneMaterial& mat = scene.materials.at(size_t(object.material));
    m.worldPerUv = worldPerUv(object, mat.normal.present() ? mat.normal.texCoord : 0);
    if (!(m.worldPerUv > 0.0f)) m.worldPerUv = 1.0f; // no uv area: relief offsets have no meaning anyway
    Bounds b;
    b.min = glm::vec3(std::numeric_limits<float>::max());
    b.max = -b.min;
    for (const Vertex& v : object.mesh.vertices) {
      glm::vec3 p = glm::vec3(object.model * glm::vec4(v.position, 1.0f));
      b.min = glm::min(b.min, p);
      b.max = glm::max(b.max, p);
    }
    m.center = b.center();
    gpu.meshes.push_back(m);
  }

  SceneStaging stage{ctx};
  const VkImageUsageFlags usage =
      VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  const VkFormat heightFormat = heightTextureFormat(ctx);
  const bool deepColour = canUse16BitColour(ctx);
  // Each texture: its image, and the staging buffer holding level 0.
  struct Upload {
    size_t texture, staging;
    MipContent content;
  };
  std::vector<Upload> uploads;
  auto newTexture = [&](uint32_t w, uint32_t h, VkFormat format, size_t bytes,
                        MipContent content = MipContent::Values) -> void* {
    gpu.textures.emplace_back();
    createImage(ctx, gpu.textures.back(), w, h, format, usage | mipImageUsage(ctx, format), mipLevelsFor(w, h),
                mipImageFlags(ctx, format));
    Buffer& b = stage.add(bytes);
    uploads.push_back({gpu.textures.size() - 1, stage.buffers.size() - 1, content});
    return b.mapped;
  };

  {
    auto* white = static_cast<uint8_t*>(newTexture(1, 1, VK_FORMAT_R8G8B8A8_UNORM, 4));
    std::memset(white, 255, 4);
    auto* flat = static_cast<uint8_t*>(newTexture(1, 1, VK_FORMAT_R8G8B8A8_UNORM, 4));
    flat[0] = flat[1] = 128;
    flat[2] = flat[3] = 255;
    auto* height = static_cast<uint16_t*>(newTexture(1, 1, heightFormat, 2));
    height[0] = heightFormat == VK_FORMAT_R16_UNORM ? 65535 : uint16_t(glm::packHalf1x16(1.0f));
  }

  std::map<TextureKey, int> made;
  auto colourTexture = [&](int imageIndex, bool srgb, MipContent content = MipContent::Values) -> int {
    TextureKey key{imageIndex, srgb, content};
    if (auto it = made.find(key); it != made.end()) return it->second;
    const SceneImage& img = scene.images.at(size_t(imageIndex));
    if (img.rgba.empty()) throw std::runtime_error(img.name + ": has no colour pixels");
    const size_t texels = size_t(img.width) * size_t(img.height);
    const bool deep = img.bits == 16 && !srgb && deepColour;
    if (deep) {
      auto* dst = static_cast<uint16_t*>(
          newTexture(uint32_t(img.width), uint32_t(img.height), VK_FORMAT_R16G16B16A16_UNORM, texels * 8, content));
      std::memcpy(dst, img.rgba.data(), texels * 8);
      // glTF gives a normal texture's alpha no meaning; here it is the unit normal's length.
      if (content == MipContent::NormalMap)
        for (size_t i = 0; i < texels; ++i) dst[i * 4 + 3] = 65535;
    } else {
      auto* dst = static_cast<uint8_t*>(newTexture(uint32_t(img.width), uint32_t(img.height),
                                                   srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM, texels * 4, content));
      const int shift = img.bits == 16 ? 8 : 0;
      for (size_t i = 0; i < texels * 4; ++i) {
        // 16 → 8 bits rounds to nearest (v·255/65535 = (v + 128) / 257 for the top byte).
        dst[i] = shift ? uint8_t((uint32_t(img.rgba[i]) * 255u + 32767u) / 65535u) : uint8_t(img.rgba[i]);
      }
      if (content == MipContent::NormalMap)
        for (size_t i = 0; i < texels; ++i) dst[i * 4 + 3] = 255;
    }
    made[key] = int(gpu.textures.size() - 1);
    return made[key];
  };
  auto heightTexture = [&](int imageIndex) -> int {
    TextureKey key{imageIndex, false};
    if (auto it = made.find(key); it != made.end()) return it->second;
    const SceneImage& img = scene.images.at(size_t(imageIndex));
    if (img.grey.empty()) throw std::runtime_error(img.name + ": is not a height image");
    const size_t texels = size_t(img.width) * size_t(img.height);
    auto* h16 = static_cast<uint16_t*>(newTexture(uint32_t(img.width), uint32_t(img.height), heightFormat, texels * 2));
    for (size_t i = 0; i < texels; ++i) {
      float h = std::clamp(img.grey[i], 0.0f, 1.0f);
      h16[i] = heightFormat == VK_FORMAT_R16_UNORM ? uint16_t(h * 65535.0f + 0.5f) : uint16_t(glm::packHalf1x16(h));
    }
    made[key] = int(gpu.textures.size() - 1);
    return made[key];
  };
  // The normal map the compute pass makes from heights, with the relief depth's strength.
  auto normalFromHeight = [&](int imageIndex, float worldUnitsPerUv, double& kernelMs) -> int {
    const SceneImage& img = scene.images.at(size_t(imageIndex));
    gpu.normalStrength = strengthFromDepth(reliefDepth, img.width, worldUnitsPerUv);
    auto* dst = static_cast<uint8_t*>(newTexture(uint32_t(img.width), uint32_t(img.height), VK_FORMAT_R8G8B8A8_UNORM,
                                                 size_t(img.width) * size_t(img.height) * 4, MipContent::NormalMap));
    kernelMs += normalsFromHeights(ctx, normalPass, img, gpu.normalStrength, dst);
    gpu.heightNormals.push_back({int(gpu.textures.size() - 1), imageIndex, worldUnitsPerUv});
    return int(gpu.textures.size() - 1);
  };

  // Samplers: [0] glTF's default, then the scene's.
  gpu.samplers.push_back(createSampler(ctx, SceneSampler{}));
  for (const SceneSampler& s : scene.samplers) gpu.samplers.push_back(createSampler(ctx, s));

  // Materials: uniforms in one buffer, one descriptor set each.
  const VkDeviceSize align = std::max<VkDeviceSize>(ctx.properties.limits.minUniformBufferOffsetAlignment, 16);
  const VkDeviceSize stride = (sizeof(shader::MaterialUniforms) + align - 1) / align * align;
  createBuffer(ctx, gpu.materialUniforms, stride * scene.materials.size(), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUse::Upload);
  const VkShaderStageFlags stages = sceneStages(ctx);
  VkDescriptorSetLayoutBinding bindings[MATERIAL_BINDING_COUNT];
  bindings[0] = {MATERIAL_BINDING_UNIFORMS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr};
  for (uint32_t b = 1; b < MATERIAL_BINDING_COUNT; ++b)
    bindings[b] = {b, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stages, nullptr};
  gpu.materialLayout = createSetLayout(ctx, bindings, MATERIAL_BINDING_COUNT);
  const uint32_t sets = uint32_t(scene.materials.size());
  VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, sets},
                                   {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, sets * (MATERIAL_BINDING_COUNT - 1)}};
  VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  poolInfo.maxSets = sets;
  poolInfo.poolSizeCount = 2;
  poolInfo.pPoolSizes = sizes;
  VK_CHECK(vkCreateDescriptorPool(ctx.device, &poolInfo, nullptr, &gpu.pool));

  double kernelMs = 0.0;
  struct Binding {
    int texture;
    int sampler;
  };
  std::vector<std::array<Binding, MATERIAL_BINDING_COUNT>> materialTextures;
  gpu.hasRelief = true;
  std::vector<bool> drawn(scene.materials.size(), false);
  for (const SceneObject& o : scene.objects) drawn.at(size_t(o.material)) = true;
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const SceneMaterial& m = scene.materials[i];
    auto sampler = [&](const TextureRef& t) { return t.sampler >= 0 ? t.sampler + 1 : 0; };
    auto colour = [&](const TextureRef& t, bool srgb, int fallback) {
      return t.present() ? Binding{colourTexture(t.image, srgb), sampler(t)} : Binding{fallback, 0};
    };
    std::array<Binding, MATERIAL_BINDING_COUNT> tex{};
    tex[MATERIAL_BINDING_BASE_COLOR] = colour(m.baseColor, true, kWhite);
    tex[MATERIAL_BINDING_METALLIC_ROUGHNESS] = colour(m.metallicRoughness, false, kWhite);
    tex[MATERIAL_BINDING_OCCLUSION] = colour(m.occlusion, false, kWhite);
    tex[MATERIAL_BINDING_EMISSIVE] = colour(m.emissive, true, kWhite);
    const bool hasHeight = m.height.present();
    tex[MATERIAL_BINDING_HEIGHT] = hasHeight ? Binding{heightTexture(m.height.image), sampler(m.height)} : Binding{kFlatHeight, 0};
    if (m.normalFromHeight && hasHeight) {
      // World units per uv over every object with this material: the strength is one number per map.
      double area = 0, weight = 0;
      for (size_t k = 0; k < scene.objects.size(); ++k)
        if (scene.objects[k].material == int(i)) {
          double n = double(scene.objects[k].mesh.indices.size());
          area += n * gpu.meshes[k].worldPerUv;
          weight += n;
        }
      tex[MATERIAL_BINDING_NORMAL] = {normalFromHeight(m.height.image, float(area / std::max(weight, 1.0)), kernelMs),
                                      sampler(m.height)};
    } else {
      tex[MATERIAL_BINDING_NORMAL] = m.normal.present() ? Binding{colourTexture(m.normal.image, false, MipContent::NormalMap),
                                                                  sampler(m.normal)}
                                                        : Binding{kFlatNormal, 0};
    }
    if (drawn[i] && !hasHeight) gpu.hasRelief = false;
    materialTextures.push_back(tex);

    shader::MaterialUniforms u{};
    u.baseColorFactor = m.baseColorFactor;
    u.emissiveFactor = m.emissiveFactor;
    u.metallicFactor = m.metallicFactor;
    u.roughnessFactor = m.roughnessFactor;
    u.normalScale = m.normalScale;
    u.occlusionStrength = m.occlusionStrength;
    u.alphaCutoff = m.alphaCutoff;
    u.alphaMode = uint32_t(m.alphaMode);
    u.doubleSided = m.doubleSided;
    const int heightSet = m.normal.present() ? m.normal.texCoord : m.height.texCoord;
    u.baseColorTexCoord = uint32_t(m.baseColor.texCoord);
    u.metallicRoughnessTexCoord = uint32_t(m.metallicRoughness.texCoord);
    u.normalTexCoord = uint32_t(heightSet);
    u.occlusionTexCoord = uint32_t(m.occlusion.texCoord);
    u.emissiveTexCoord = uint32_t(m.emissive.texCoord);
    u.heightTexCoord = uint32_t(heightSet);
    std::memcpy(static_cast<uint8_t*>(gpu.materialUniforms.mapped) + stride * i, &u, sizeof(u));
    GpuMaterial gm;
    gm.alphaMode = m.alphaMode;
    gm.doubleSided = m.doubleSided;
    gm.hasHeight = hasHeight;
    gpu.materials.push_back(gm);
  }
  flushBuffer(ctx, gpu.materialUniforms);
  gpu.normalMapMs = kernelMs;

  // Upload every texture and make its mips in one submission.
  for (Buffer& b : stage.buffers) flushBuffer(ctx, b);
  uint32_t levels = 0;
  for (const Image& t : gpu.textures) levels += t.mipLevels - 1;
  createMipGenerator(ctx, stage.mips, levels);
  createGpuTimer(ctx, stage.timer, 1);
  VkCommandBuffer cmd = beginOneShot(ctx);
  resetGpuTimer(cmd, stage.timer);
  uint32_t pass = timePassBegin(cmd, stage.timer);
  for (const Upload& u : uploads) copyBufferToLevel0(cmd, stage.buffers[u.staging], gpu.textures[u.texture]);
  for (const Upload& u : uploads) recordMips(cmd, ctx, stage.mips, gpu.textures[u.texture], textureReaders(ctx), u.content);
  timePassEnd(cmd, stage.timer, pass);
  submitAndWait(ctx, cmd);
  gpu.uploadMs = readGpuTimes(ctx, stage.timer)[0];

  // Descriptor sets, now that every texture exists.
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = gpu.pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &gpu.materialLayout;
    VK_CHECK(vkAllocateDescriptorSets(ctx.device, &alloc, &gpu.materials[i].set));
    VkDescriptorBufferInfo ubo{gpu.materialUniforms.buffer, stride * i, sizeof(shader::MaterialUniforms)};
    VkDescriptorImageInfo images[MATERIAL_BINDING_COUNT]{};
    VkWriteDescriptorSet writes[MATERIAL_BINDING_COUNT]{};
    for (uint32_t b = 0; b < MATERIAL_BINDING_COUNT; ++b) {
      writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[b].dstSet = gpu.materials[i].set;
      writes[b].dstBinding = b;
      writes[b].descriptorCount = 1;
      writes[b].descriptorType = bindings[b].descriptorType;
      if (b == MATERIAL_BINDING_UNIFORMS) {
        writes[b].pBufferInfo = &ubo;
      } else {
        const Binding& t = materialTextures[i][b];
        images[b] = {gpu.samplers[size_t(t.sampler)], gpu.textures[size_t(t.texture)].view,
                     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        writes[b].pImageInfo = &images[b];
      }
    }
    vkUpdateDescriptorSets(ctx.device, MATERIAL_BINDING_COUNT, writes, 0, nullptr);
  }
}

} // namespace

bool needsHeights(RenderMode mode) { return mode != RenderMode::Diffuse && mode != RenderMode::Normal; }

const char* toString(DebugChannel channel) {
  switch (channel) {
  case DebugChannel::None: return "none";
  case DebugChannel::Normal: return "normal";
  case DebugChannel::GeometryNormal: return "geometry-normal";
  case DebugChannel::Tangent: return "tangent";
  case DebugChannel::Bitangent: return "bitangent";
  case DebugChannel::Uv: return "uv";
  case DebugChannel::NormalTexture: return "normal-texture";
  case DebugChannel::Height: return "height";
  case DebugChannel::Handedness: return "handedness";
  }
  return "?";
}

uint32_t patchesPerDraw(float maxLevel) {
  uint32_t level = uint32_t(std::ceil(std::max(maxLevel, 1.0f)));
  return std::max<uint32_t>(1, 65535u / ((level + 1) * (level + 1)));
}

void createSceneGpu(const Context& ctx, SceneGpu& gpu, const Scene& scene, EnvironmentGpu&& environment,
                    float reliefDepth, NormalMapPass& normalPass) {
  gpu.environment = std::exchange(environment, EnvironmentGpu{}); // owned by gpu from here, errors included
  ScopeExit onFailure([&] { destroySceneGpu(ctx, gpu); }); // every destroy below accepts what was never created
  fillScene(ctx, gpu, scene, reliefDepth, normalPass);
  onFailure.dismiss();
}

void setReliefDepth(const Context& ctx, SceneGpu& gpu, const Scene& scene, float reliefDepth, NormalMapPass& normalPass) {
  gpu.reliefDepth = reliefDepth;
  if (gpu.heightNormals.empty()) return;
  SceneStaging stage{ctx};
  double kernelMs = 0.0;
  uint32_t levels = 0;
  for (const SceneGpu::HeightNormals& made : gpu.heightNormals) {
    const SceneImage& img = scene.images.at(size_t(made.image));
    gpu.normalStrength = strengthFromDepth(reliefDepth, img.width, made.worldPerUv);
    Buffer& b = stage.add(size_t(img.width) * size_t(img.height) * 4);
    kernelMs += normalsFromHeights(ctx, normalPass, img, gpu.normalStrength, static_cast<uint8_t*>(b.mapped));
    flushBuffer(ctx, b);
    levels += gpu.textures[size_t(made.texture)].mipLevels - 1;
  }
  createMipGenerator(ctx, stage.mips, levels);
  VkCommandBuffer cmd = beginOneShot(ctx);
  for (size_t i = 0; i < gpu.heightNormals.size(); ++i) {
    const Image& texture = gpu.textures[size_t(gpu.heightNormals[i].texture)];
    // Earlier frames sampled every level: the new texels are written after those reads.
    imageBarrier(cmd, texture.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, textureReaders(ctx), VK_ACCESS_2_NONE,
                 VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {texture.width, texture.height, 1};
    vkCmdCopyBufferToImage(cmd, stage.buffers[i].buffer, texture.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    recordMips(cmd, ctx, stage.mips, texture, textureReaders(ctx), MipContent::NormalMap);
  }
  submitAndWait(ctx, cmd);
  gpu.normalMapMs = kernelMs;
}

void destroySceneGpu(const Context& ctx, SceneGpu& gpu) {
  for (auto& m : gpu.meshes) {
    destroyBuffer(ctx, m.vertices);
    destroyBuffer(ctx, m.indices);
  }
  for (Image& t : gpu.textures) destroyImage(ctx, t);
  for (VkSampler s : gpu.samplers) vkDestroySampler(ctx.device, s, nullptr);
  destroyBuffer(ctx, gpu.materialUniforms);
  vkDestroyDescriptorPool(ctx.device, gpu.pool, nullptr);
  vkDestroyDescriptorSetLayout(ctx.device, gpu.materialLayout, nullptr);
  destroyEnvironmentGpu(ctx, gpu.environment);
  gpu = {};
}

namespace {

struct SceneShaders {
  VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE, tesc = VK_NULL_HANDLE, tese = VK_NULL_HANDLE;
};

VkPipeline createScenePipeline(const Context& ctx, const Renderer& r, const SceneShaders& shaders,
                               const Renderer::PipelineKey& key) {
  const RenderMode mode = key.mode;
  const bool blended = key.blended;
  const bool tess = mode == RenderMode::Displacement;
  int32_t modeId = int32_t(mode);
  VkSpecializationMapEntry entry{0, 0, sizeof(int32_t)};
  VkSpecializationInfo spec{1, &entry, sizeof(modeId), &modeId};
  std::vector<VkPipelineShaderStageCreateInfo> stages;
  auto addStage = [&](VkShaderStageFlagBits stage, VkShaderModule module, const VkSpecializationInfo* s) {
    VkPipelineShaderStageCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage = stage;
    info.module = module;
    info.pName = "main";
    info.pSpecializationInfo = s;
    stages.push_back(info);
  };
  addStage(VK_SHADER_STAGE_VERTEX_BIT, shaders.vert, nullptr);
  if (tess) {
    addStage(VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT, shaders.tesc, nullptr);
    addStage(VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT, shaders.tese, nullptr);
  }
  addStage(VK_SHADER_STAGE_FRAGMENT_BIT, shaders.frag, &spec);

  VkVertexInputBindingDescription binding{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
  VkVertexInputAttributeDescription attributes[5] = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
      {2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)},
      {3, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, tangent)},
      {4, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv1)},
  };
  VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vertexInput.vertexBindingDescriptionCount = 1;
  vertexInput.pVertexBindingDescriptions = &binding;
  vertexInput.vertexAttributeDescriptionCount = 5;
  vertexInput.pVertexAttributeDescriptions = attributes;
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = tess ? VK_PRIMITIVE_TOPOLOGY_PATCH_LIST : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineTessellationStateCreateInfo tessState{VK_STRUCTURE_TYPE_PIPELINE_TESSELLATION_STATE_CREATE_INFO};
  tessState.patchControlPoints = 3;
  VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  raster.polygonMode = key.wireframe ? VK_POLYGON_MODE_LINE : VK_POLYGON_MODE_FILL;
  raster.lineWidth = 1.0f;
  raster.cullMode = key.doubleSided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT;
  // Meshes are counter-clockwise seen from outside (glTF). The projection's y flip and Vulkan's
  // y-down framebuffer cancel, so counter-clockwise stays front-facing, unless the transform
  // mirrors (negative determinant), which reverses every winding.
  raster.frontFace = key.mirrored ? VK_FRONT_FACE_CLOCKWISE : VK_FRONT_FACE_COUNTER_CLOCKWISE;
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  depth.depthTestEnable = VK_TRUE;
  depth.depthWriteEnable = blended ? VK_FALSE : VK_TRUE; // blended surfaces must not hide what is behind them
  depth.depthCompareOp = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState blendAttachment{};
  blendAttachment.colorWriteMask = 0xF;
  if (blended) {
    blendAttachment.blendEnable = VK_TRUE;
    blendAttachment.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    blendAttachment.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blendAttachment.colorBlendOp = VK_BLEND_OP_ADD;
    blendAttachment.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    blendAttachment.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blendAttachment.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  blend.attachmentCount = 1;
  blend.pAttachments = &blendAttachment;
  VkDynamicState dynamics[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamics;
  VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  rendering.colorAttachmentCount = 1;
  rendering.pColorAttachmentFormats = &r.colorFormat;
  rendering.depthAttachmentFormat = r.depthFormat;

  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
  info.stageCount = uint32_t(stages.size());
  info.pStages = stages.data();
  info.pVertexInputState = &vertexInput;
  info.pInputAssemblyState = &assembly;
  info.pTessellationState = tess ? &tessState : nullptr;
  info.pViewportState = &viewport;
  info.pRasterizationState = &raster;
  info.pMultisampleState = &multisample;
  info.pDepthStencilState = &depth;
  info.pColorBlendState = &blend;
  info.pDynamicState = &dynamic;
  info.layout = r.layout;
  VkPipeline pipeline;
  VK_CHECK(vkCreateGraphicsPipelines(ctx.device, ctx.pipelineCache.handle, 1, &info, nullptr, &pipeline));
  return pipeline;
}

} // namespace

void createRenderer(const Context& ctx, Renderer& r, const SceneGpu& scene, VkFormat colorFormat, VkFormat depthFormat,
                    bool wireframe) {
  if (wireframe && !ctx.fillModeNonSolid) throw std::logic_error("createRenderer: wireframe needs fillModeNonSolid");
  r.colorFormat = colorFormat;
  r.depthFormat = depthFormat;
  const VkShaderStageFlags stages = sceneStages(ctx);
  VkDescriptorSetLayoutBinding bindings[4] = {
      {SCENE_BINDING_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
      {SCENE_BINDING_ENV_SPECULAR, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
      {SCENE_BINDING_ENV_IRRADIANCE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
      {SCENE_BINDING_BRDF_LUT, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
  };
  r.frameLayout = createSetLayout(ctx, bindings, 4);
  VkDescriptorSetLayout sets[2] = {r.frameLayout, scene.materialLayout};
  r.layout = createPipelineLayout(ctx, sets, 2, {stages, 0, sizeof(shader::DrawConstants)});

  VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kFramesInFlight},
                                   {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 3 * kFramesInFlight}};
  VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  poolInfo.maxSets = kFramesInFlight;
  poolInfo.poolSizeCount = 2;
  poolInfo.pPoolSizes = sizes;
  VK_CHECK(vkCreateDescriptorPool(ctx.device, &poolInfo, nullptr, &r.pool));
  const EnvironmentGpu& env = scene.environment;
  VkDescriptorImageInfo images[3] = {
      {env.equirect, env.specular.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
      {env.equirect, env.irradiance.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
      {env.lut, env.brdfLut.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
  };
  for (uint32_t slot = 0; slot < kFramesInFlight; ++slot) {
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = r.pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &r.frameLayout;
    VK_CHECK(vkAllocateDescriptorSets(ctx.device, &alloc, &r.frameSets[slot]));
    createBuffer(ctx, r.uniforms[slot], sizeof(shader::FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUse::Upload);
    VkDescriptorBufferInfo ubo{r.uniforms[slot].buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet writes[4]{};
    for (int i = 0; i < 4; ++i) {
      writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[i].dstSet = r.frameSets[slot];
      writes[i].dstBinding = bindings[i].binding;
      writes[i].descriptorCount = 1;
      writes[i].descriptorType = bindings[i].descriptorType;
      if (i == 0) writes[i].pBufferInfo = &ubo;
      else writes[i].pImageInfo = &images[i - 1];
    }
    vkUpdateDescriptorSets(ctx.device, 4, writes, 0, nullptr);
  }

  // Every pipeline once per run, up front: never while recording a frame. Blended pipelines only
  // where the target format can blend (debug targets draw blended materials opaque).
  const bool canBlend = formatSupports(ctx, colorFormat, VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT);
  std::set<std::tuple<bool, bool, bool>> states;
  for (const GpuMesh& mesh : scene.meshes) {
    const GpuMaterial& m = scene.materials[size_t(mesh.material)];
    states.insert({m.doubleSided, glm::determinant(glm::mat3(mesh.model)) < 0.0f, canBlend && m.alphaMode == AlphaMode::Blend});
  }
  SceneShaders shaders;
  ScopeExit release([&] {
    for (VkShaderModule m : {shaders.vert, shaders.frag, shaders.tesc, shaders.tese}) vkDestroyShaderModule(ctx.device, m, nullptr);
  });
  shaders.vert = loadShader(ctx, "scene.vert");
  shaders.frag = loadShader(ctx, "scene.frag");
  if (ctx.tessellation) {
    shaders.tesc = loadShader(ctx, "displace.tesc");
    shaders.tese = loadShader(ctx, "displace.tese");
  }
  for (int m = 0; m < kRenderModeCount; ++m) {
    if (RenderMode(m) == RenderMode::Displacement && !ctx.tessellation) continue;
    for (auto [doubleSided, mirrored, blended] : states)
      for (bool lines : {false, true}) {
        if (lines && !wireframe) continue;
        Renderer::PipelineKey key{RenderMode(m), doubleSided, mirrored, blended, lines};
        r.pipelines[key] = createScenePipeline(ctx, r, shaders, key);
      }
  }
}

void destroyRenderer(const Context& ctx, Renderer& r) {
  for (auto& [key, p] : r.pipelines) vkDestroyPipeline(ctx.device, p, nullptr);
  for (Buffer& b : r.uniforms) destroyBuffer(ctx, b);
  vkDestroyDescriptorPool(ctx.device, r.pool, nullptr);
  vkDestroyPipelineLayout(ctx.device, r.layout, nullptr);
  vkDestroyDescriptorSetLayout(ctx.device, r.frameLayout, nullptr);
  r = {};
}

void checkModeSupported(const Context& ctx, const SceneGpu& scene, RenderMode mode) {
  if (mode == RenderMode::Displacement && !ctx.tessellation)
    throw std::runtime_error("displacement needs tessellation shaders, which this run does not have (device '" +
                             ctx.deviceName + "' lacks the tessellationShader feature, or they were turned off); "
                             "every other mode works without them");
  if (needsHeights(mode) && !scene.hasRelief)
    throw std::runtime_error(std::string(toString(mode)) + " needs heights, and the scene has none");
}

void recordViews(VkCommandBuffer cmd, const Context& ctx, Renderer& r, const SceneGpu& scene,
                 const std::vector<View>& views, const RenderSettings& settings, VkImage colorImage, VkImageView color,
                 VkImage depthImage, VkImageView depth, GpuTimer& timer, uint32_t slot) {
  if (views.empty()) return;
  if (slot >= kFramesInFlight) throw std::logic_error("recordViews: no such frame slot");
  // One uniform block serves every view: they share the camera, and their sizes differ by at
  // most a pixel (compare's odd-sized halves).
  const float maxLevel = settings.tessLevel > 0.0f
                             ? std::min(settings.tessLevel, float(ctx.properties.limits.maxTessellationGenerationLevel))
                             : float(ctx.properties.limits.maxTessellationGenerationLevel);
  RenderSettings clamped = settings;
  if (clamped.tessLevel > 0.0f) clamped.tessLevel = maxLevel;
  auto uniforms = frameUniforms(clamped, scene.reliefDepth, views[0].rect.extent, maxLevel);
  std::memcpy(r.uniforms[slot].mapped, &uniforms, sizeof(uniforms));
  flushBuffer(ctx, r.uniforms[slot]);

  // Draw order: opaque and alpha-tested meshes, then blended ones back to front by their centres.
  std::vector<size_t> opaque, blended;
  for (size_t i = 0; i < scene.meshes.size(); ++i)
    (scene.materials[size_t(scene.meshes[i].material)].alphaMode == AlphaMode::Blend ? blended : opaque).push_back(i);
  const glm::vec3 eye = cameraPosition(settings.view);
  std::stable_sort(blended.begin(), blended.end(), [&](size_t a, size_t b) {
    return glm::distance(scene.meshes[a].center, eye) > glm::distance(scene.meshes[b].center, eye);
  });

  const VkShaderStageFlags pushStages = sceneStages(ctx);
  for (size_t i = 0; i < views.size(); ++i) {
    const View& view = views[i];
    if (i > 0) {
      // The views share the attachments: order this view's writes after the previous view's.
      imageBarrier(cmd, colorImage, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                   VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT);
      const VkPipelineStageFlags2 depthStages =
          VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
      imageBarrier(cmd, depthImage, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                   VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, depthStages, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                   depthStages,
                   VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    }
    // Each view is its own rendering instance, cleared over its own rectangle, so its timestamps
    // enclose its work: lavapipe rasterises a rendering instance's draws when the instance ends.
    uint32_t pass = timePassBegin(cmd, timer);
    VkRenderingAttachmentInfo colorAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    colorAttachment.imageView = color;
    colorAttachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colorAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    colorAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    // Debug images are measurements: the background is zero, never a vector.
    if (settings.debug == DebugChannel::None) colorAttachment.clearValue.color = {{0.02f, 0.025f, 0.03f, 1.0f}};
    else colorAttachment.clearValue.color = {{0.0f, 0.0f, 0.0f, 0.0f}};
    VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depthAttachment.imageView = depth;
    depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    depthAttachment.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = view.rect;
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &colorAttachment;
    rendering.pDepthAttachment = &depthAttachment;
    vkCmdBeginRendering(cmd, &rendering);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.layout, 0, 1, &r.frameSets[slot], 0, nullptr);
    VkViewport vp{float(view.rect.offset.x), float(view.rect.offset.y), float(view.rect.extent.width),
                  float(view.rect.extent.height), 0.0f, 1.0f};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &view.rect);
    const bool tess = view.mode == RenderMode::Displacement;
    const uint32_t batch = tess ? 3 * patchesPerDraw(maxLevel) : UINT32_MAX;
    for (const auto* list : {&opaque, &blended}) {
      VkPipeline bound = VK_NULL_HANDLE;
      int boundMaterial = -1;
      for (size_t index : *list) {
        const GpuMesh& mesh = scene.meshes[index];
        const GpuMaterial& material = scene.materials[size_t(mesh.material)];
        const glm::mat3 m3(mesh.model);
        const float det = glm::determinant(m3);
        Renderer::PipelineKey key{view.mode, material.doubleSided, det < 0.0f, list == &blended, settings.wireframe};
        auto it = r.pipelines.find(key);
        if (it == r.pipelines.end()) {
          key.blended = false; // a target that cannot blend draws blended materials opaque
          it = r.pipelines.find(key);
        }
        if (it == r.pipelines.end()) throw std::logic_error("renderer: no pipeline for a mode the scene needs");
        if (it->second != bound) {
          vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, it->second);
          bound = it->second;
        }
        if (mesh.material != boundMaterial) {
          vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.layout, 1, 1, &material.set, 0, nullptr);
          boundMaterial = mesh.material;
        }
        shader::DrawConstants constants{};
        constants.model = mesh.model;
        const glm::mat3 normalMatrix = glm::transpose(glm::inverse(m3));
        for (int c = 0; c < 3; ++c) constants.normalMatrix[c] = glm::vec4(normalMatrix[c], 0.0f);
        constants.worldPerUv = mesh.worldPerUv;
        constants.bitangentSign = det < 0.0f ? -1.0f : 1.0f;
        vkCmdPushConstants(cmd, r.layout, pushStages, 0, sizeof(constants), &constants);
        VkDeviceSize offset = 0;
        vkCmdBindVertexBuffers(cmd, 0, 1, &mesh.vertices.buffer, &offset);
        vkCmdBindIndexBuffer(cmd, mesh.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        for (uint32_t first = 0; first < mesh.indexCount; first += batch)
          vkCmdDrawIndexed(cmd, std::min(batch, mesh.indexCount - first), 1, first, 0, 0);
      }
    }
    vkCmdEndRendering(cmd);
    timePassEnd(cmd, timer, pass);
  }
}

} // namespace vkdemo
