#version 460
// Every shading mode of SPEC.md §5, one pipeline per mode (MODE is a specialisation constant,
// so each pipeline contains only its own technique), lit the way glTF 2.0 says (pbr.glsl).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "include/scene_interface.glsl"
#include "include/relief.glsl"
#include "include/bump.glsl"
#include "include/parallax.glsl"
#include "include/pom.glsl"
#include "include/pbr.glsl"

layout(constant_id = 0) const int MODE = MODE_NORMAL;

layout(location = 0) in vec3 inWorldPos;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inTangent;
layout(location = 3) in vec2 inUv;
layout(location = 4) in vec2 inUv1;

layout(location = 0) out vec4 outColor;

// Texture coordinates per set, and their screen derivatives, taken before any branch: inside
// non-uniform control flow implicit derivatives are undefined (see pom.glsl). Plain variables,
// not arrays: a dynamically indexed local array goes to scratch memory on llvmpipe, far slower
// (docs/techniques.md, "Renderer choices measured on lavapipe").
vec2 uv0, uv1, dx0, dy0, dx1, dy1;

vec4 sampleSet(sampler2D map, uint set) {
  return set != 0u ? textureGrad(map, uv1, dx1, dy1) : textureGrad(map, uv0, dx0, dy0);
}

vec4 debugColor(int channel, vec3 n, vec3 ng, vec3 t, vec3 b, float w, vec2 uv, vec3 texel, float h) {
  if (channel == DEBUG_NORMAL) return vec4(0.5 * n + 0.5, 1.0);
  if (channel == DEBUG_GEOMETRY_NORMAL) return vec4(0.5 * ng + 0.5, 1.0);
  if (channel == DEBUG_TANGENT) return vec4(0.5 * t + 0.5, 1.0);
  if (channel == DEBUG_BITANGENT) return vec4(0.5 * b + 0.5, 1.0);
  if (channel == DEBUG_UV) return vec4(uv, 0.0, 1.0);
  if (channel == DEBUG_NORMAL_TEXTURE) return vec4(texel, 1.0);
  if (channel == DEBUG_HEIGHT) return vec4(vec3(h), 1.0);
  return vec4(vec3(0.5 * w + 0.5), 1.0); // DEBUG_HANDEDNESS
}

void main() {
  uv0 = inUv;
  uv1 = inUv1;
  dx0 = dFdx(uv0);
  dy0 = dFdy(uv0);
  dx1 = dFdx(uv1);
  dy1 = dFdy(uv1);
  // The geometric surface's cosine to the light and its change over the pixel, before any branch.
  float geometricNl = dot(normalize(inNormal) * (material.doubleSided != 0u && !gl_FrontFacing ? -1.0 : 1.0), frame.lightDir);
  float geometricNlWidth = fwidth(geometricNl);
  // The tangent frame. Seed frame (SPEC.md §4, step 3): renormalise, re-orthogonalise, rebuild
  // B' = m N×T'. Otherwise the frame as interpolated: B = w·N×T with N, T unnormalised, the
  // transform MikkTSpace's bakers invert.
  float w = inTangent.w < 0.0 ? -1.0 : 1.0;
  vec3 n = normalize(inNormal);
  vec3 t, b;
  if (frame.seedFrame != 0u) {
    t = normalize(inTangent.xyz - dot(inTangent.xyz, n) * n);
    b = w * cross(n, t);
  } else {
    t = inTangent.xyz;
    b = w * cross(inNormal, inTangent.xyz);
  }
  vec3 tn = frame.seedFrame != 0u ? n : inNormal;
  // Double-sided: a back face is lit as the front of a surface facing the other way, so the
  // whole frame turns over (glTF: "back-face normals MUST be reversed"; the tangent and
  // bitangent with it, so the normal map's relief turns over too).
  if (material.doubleSided != 0u && !gl_FrontFacing) {
    n = -n;
    tn = -tn;
    t = -t;
    b = -b;
  }
  mat3 tbn = mat3(t, b, tn); // tangent → world
  vec3 v = normalize(frame.cameraPos - inWorldPos);
  vec3 l = frame.lightDir;
  // Tangent space of an orthonormal frame: the transpose is the inverse.
  mat3 toTangent = transpose(mat3(normalize(t), normalize(b), n));
  vec3 viewTs = toTangent * v;

  // Relief modes move the height texture's coordinates (the normal texture's set); textures on
  // the same set move with them.
  bool set1 = material.heightTexCoord != 0u;
  vec2 uv = set1 ? uv1 : uv0, dx = set1 ? dx1 : dx0, dy = set1 ? dy1 : dy0;
  float shadow = 1.0;
  if (MODE == MODE_PARALLAX) {
    uv = parallaxUv(uv, viewTs, dx, dy);
  } else if (MODE == MODE_STEEP || MODE == MODE_POM) {
    ReliefHit hit = marchRelief(uv, viewTs, dx, dy, MODE == MODE_POM);
    uv = hit.uv;
    if (MODE == MODE_POM && frame.shadows != 0u) shadow = reliefShadow(hit, toTangent * l, dx, dy);
  }
  if (set1) uv1 = uv;
  else uv0 = uv;
  vec4 baseColor = material.baseColorFactor * sampleSet(baseColorMap, material.baseColorTexCoord);
  if (int(material.alphaMode) == ALPHA_MASK && baseColor.a < material.alphaCutoff) discard;

  // rgb: the direction; a: the mean normal's length over the texel's footprint (mips.comp).
  vec4 texel = sampleSet(normalMap, material.normalTexCoord);
  vec3 normalTs;
  if (MODE == MODE_DIFFUSE) normalTs = vec3(0.0, 0.0, 1.0);
  else if (MODE == MODE_BUMP) normalTs = bumpNormal(uv, dx, dy);
  else normalTs = normalize((2.0 * texel.rgb - 1.0) * vec3(vec2(material.normalScale), 1.0)); // SPEC.md §1 decode, glTF scale
  vec3 shadingN = normalize(tbn * normalTs);

  int channel = int(frame.debugChannel);
  if (channel != DEBUG_NONE) {
    float h = textureGrad(heightMap, uv, dx, dy).r;
    outColor = debugColor(channel, shadingN, n, normalize(t), normalize(b), w, uv, texel.rgb, h);
    return;
  }

  vec4 mr = sampleSet(metallicRoughnessMap, material.metallicRoughnessTexCoord);
  SurfacePbr s;
  s.baseColor = baseColor.rgb;
  s.metallic = clamp(material.metallicFactor * mr.b, 0.0, 1.0);
  s.roughness = clamp(material.roughnessFactor * mr.g, 0.03, 1.0);
  // Specular anti-aliasing in every mode that shades with the relief's normals. Bump takes its
  // normal from the heights, not the normal map, but the map is the same relief's (the built-in
  // material's is made from those very heights), so its mean length measures the same spread.
  if (MODE != MODE_DIFFUSE && frame.specularAntiAliasing != 0u) s.roughness = toksvigRoughness(s.roughness, texel.a, material.normalScale);
  s.occlusion = mix(1.0, sampleSet(occlusionMap, material.occlusionTexCoord).r, material.occlusionStrength);
  s.emissive = material.emissiveFactor * sampleSet(emissiveMap, material.emissiveTexCoord).rgb;

  // A mapped normal can face a light that the geometric surface faces away from (Schüssler et
  // al. 2017, "Microfacet-based Normal Mapping for Robust Monte Carlo Path Tracing", where this
  // light leaking through the surface is one of the problems set out). The surface is opaque:
  // light from below its tangent plane is blocked, a step in N_g·L. Above that plane the BRDF
  // with the mapped normal decides alone, so a light 5° above the slab lights it exactly as the
  // BRDF says (the fade this replaces dimmed it ×0.77). The step is box-filtered over the
  // pixel's footprint, so a curved mesh's terminator is antialiased, not a jagged line.
  float horizon = clamp(geometricNl / max(geometricNlWidth, 1e-4) + 0.5, 0.0, 1.0);
  vec3 color = shadeDirectional(s, shadingN, v, l, frame.lightIlluminance) * shadow * horizon;
  color += shadeEnvironment(s, shadingN, v) + s.emissive;
  float alpha = int(material.alphaMode) == ALPHA_BLEND ? baseColor.a : 1.0;
  outColor = vec4(color, alpha);
}
