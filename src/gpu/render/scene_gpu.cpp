#include "gpu/render/scene_gpu.h"

#include "core/io/scope_exit.h"
#include "gpu/passes/mips.h"
#include "shared.h"

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <utility>
#include <stdexcept>

namespace vkdemo {

VkShaderStageFlags sceneStages(const Context& ctx) {
  return VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT |
         (ctx.tessellation ? VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT | VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT : 0);
}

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

VkPipelineStageFlags2 textureReaders(const Context& ctx) {
  return VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT |
         (ctx.tessellation ? VK_PIPELINE_STAGE_2_TESSELLATION_EVALUATION_SHADER_BIT : VK_PIPELINE_STAGE_2_NONE);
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
  // No anisotropic filtering: on lavapipe it made POM many times slower and left speckles of
  // wrong texels on steep relief; trilinear keeps every device's images alike for the golden
  // tests (docs/techniques.md, "Renderer choices measured on lavapipe").
  VkSampler sampler;
  VK_CHECK(vkCreateSampler(ctx.device, &info, nullptr, &sampler));
  return sampler;
}

// What createSceneGpu needs only while it uploads; released on every path, errors included.
struct SceneStaging {
  std::vector<Buffer> buffers;
  GpuTimer timer;
  MipGenerator mips;
};

Buffer& addStagingBuffer(const Context& ctx, SceneStaging& stage, size_t bytes) {
  stage.buffers.emplace_back();
  createBuffer(ctx, stage.buffers.back(), bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload);
  return stage.buffers.back();
}

void destroySceneStaging(const Context& ctx, SceneStaging& stage) {
  destroyMipGenerator(ctx, stage.mips);
  destroyGpuTimer(ctx, stage.timer);
  for (Buffer& b : stage.buffers) destroyBuffer(ctx, b);
  stage.buffers.clear();
}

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

  SceneStaging stage;
  ScopeExit releaseStage([&] { destroySceneStaging(ctx, stage); });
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
    Buffer& b = addStagingBuffer(ctx, stage, bytes);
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
  auto texture = [&](uint32_t binding) -> VkDescriptorSetLayoutBinding {
    return {binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stages, nullptr};
  };
  static_assert(MATERIAL_BINDING_COUNT == 7 && MATERIAL_BINDING_UNIFORMS == 0, "one binding each below");
  createDescriptorSetLayout(ctx, gpu.materialLayout,
                            {{MATERIAL_BINDING_UNIFORMS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
                             texture(MATERIAL_BINDING_BASE_COLOR), texture(MATERIAL_BINDING_METALLIC_ROUGHNESS),
                             texture(MATERIAL_BINDING_NORMAL), texture(MATERIAL_BINDING_OCCLUSION),
                             texture(MATERIAL_BINDING_EMISSIVE), texture(MATERIAL_BINDING_HEIGHT)});
  gpu.pool = createDescriptorPool(ctx, gpu.materialLayout, uint32_t(scene.materials.size()));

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
    std::vector<DescriptorInfo> infos{{gpu.materialUniforms.buffer, stride * i, sizeof(shader::MaterialUniforms)}};
    for (uint32_t b = 1; b < MATERIAL_BINDING_COUNT; ++b) {
      const Binding& t = materialTextures[i][b];
      infos.emplace_back(gpu.samplers[size_t(t.sampler)], gpu.textures[size_t(t.texture)].view,
                         VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    }
    gpu.materials[i].set = allocateDescriptorSet(ctx, gpu.pool, gpu.materialLayout, infos);
  }
}

} // namespace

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
  SceneStaging stage;
  ScopeExit releaseStage([&] { destroySceneStaging(ctx, stage); });
  double kernelMs = 0.0;
  uint32_t levels = 0;
  for (const SceneGpu::HeightNormals& made : gpu.heightNormals) {
    const SceneImage& img = scene.images.at(size_t(made.image));
    gpu.normalStrength = strengthFromDepth(reliefDepth, img.width, made.worldPerUv);
    Buffer& b = addStagingBuffer(ctx, stage, size_t(img.width) * size_t(img.height) * 4);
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
  destroyDescriptorSetLayout(ctx, gpu.materialLayout);
  destroyEnvironmentGpu(ctx, gpu.environment);
  gpu = {};
}

} // namespace vkdemo
