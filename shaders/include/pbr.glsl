// glTF 2.0 metallic-roughness shading (glTF 2.0 specification, Appendix B): Lambert diffuse,
// GGX distribution, Smith height-correlated visibility, Schlick Fresnel; one directional light
// plus image-based lighting from the prefiltered environment (split-sum approximation, with
// Fdez-Agüera's multiple-scattering energy compensation as the Khronos Sample Viewer does).

#include "include/equirect.glsl"

struct SurfacePbr {
  vec3 baseColor;
  float metallic;
  float roughness; // perceptual; α = roughness²
  float occlusion; // ambient occlusion, strength applied
  vec3 emissive;
};

// Specular anti-aliasing (Toksvig 2005, "Mipmapping Normal Maps", J. Graphics Tools 10(3)).
// Where a mip level averages normals that differ, the mean n̄ is shorter than 1; Toksvig reads
// the spread from its length: for normals spread like a Gaussian of angular variance σ² around
// their mean, |n̄| ≈ 1 / (1 + σ²), so σ² = (1 − |n̄|) / |n̄|. The lobe seen through the pixel is
// the BRDF's lobe convolved with that spread, and variances add (Toksvig's s' = s / (1 + s σ²)
// for Blinn-Phong of exponent s, whose angular variance is 1/s). In Beckmann terms (GGX's
// match near its peak; s = 2/α² − 2, Walter et al. 2007) a lobe's slope variance is α²/2, which
// gives α'² = α² + 2σ² (also Hery et al. 2014, "Geometry into Shading", eq. 3). Measured against
// a supersampled far view of the cobbles (tests/test_specular_aa.cpp), half of that, α'² = α² + σ²,
// is closer at grazing views (docs/techniques.md, "Far away: normal-map mips and specular
// anti-aliasing"). Two reasons push the same way: trilinear filtering picks its level from the
// footprint's long axis, so at grazing angles each level averages more normals than the pixel
// covers, and the cobbles' normals are not Gaussian (flat tops, steep edges: the edges shorten n̄
// more than they widen the peak).
// `slopeScale`: the normal map's XY scale (glTF normalTexture.scale), which scales the slopes.
// At level 0 |n̄| = 1 (the mips store it in alpha, mips.comp), so this changes nothing there.
float toksvigRoughness(float roughness, float meanLength, float slopeScale) {
  float variance = (1.0 - meanLength) / max(meanLength, 1e-3) * slopeScale * slopeScale;
  float alpha = roughness * roughness;
  return sqrt(sqrt(min(alpha * alpha + variance, 1.0)));
}

vec3 fresnelSchlick(vec3 f0, float vDotH) { return f0 + (1.0 - f0) * pow(clamp(1.0 - vDotH, 0.0, 1.0), 5.0); }

float distributionGgx(float nDotH, float alpha) {
  float a2 = alpha * alpha;
  float d = nDotH * nDotH * (a2 - 1.0) + 1.0;
  return a2 / (PI * d * d);
}

// V = G / (4 |N·L| |N·V|) for Smith's height-correlated masking-shadowing.
float visibilitySmithGgxCorrelated(float nDotL, float nDotV, float alpha) {
  float a2 = alpha * alpha;
  float ggxV = nDotL * sqrt(nDotV * nDotV * (1.0 - a2) + a2);
  float ggxL = nDotV * sqrt(nDotL * nDotL * (1.0 - a2) + a2);
  float s = ggxV + ggxL;
  return s > 0.0 ? 0.5 / s : 0.0;
}

// Radiance toward v from a directional light of illuminance `e` arriving from l.
vec3 shadeDirectional(SurfacePbr s, vec3 n, vec3 v, vec3 l, vec3 e) {
  float nDotL = clamp(dot(n, l), 0.0, 1.0);
  if (nDotL <= 0.0) return vec3(0.0);
  float nDotV = clamp(abs(dot(n, v)), 1e-4, 1.0);
  vec3 h = normalize(l + v);
  float nDotH = clamp(dot(n, h), 0.0, 1.0), vDotH = clamp(dot(v, h), 0.0, 1.0);
  float alpha = s.roughness * s.roughness;
  vec3 f0 = mix(vec3(0.04), s.baseColor, s.metallic);
  vec3 cDiff = mix(s.baseColor, vec3(0.0), s.metallic);
  vec3 f = fresnelSchlick(f0, vDotH);
  vec3 diffuse = (1.0 - f) * cDiff / PI;
  vec3 specular = f * distributionGgx(nDotH, alpha) * visibilitySmithGgxCorrelated(nDotL, nDotV, alpha);
  return (diffuse + specular) * e * nDotL;
}

vec3 shadeEnvironment(SurfacePbr s, vec3 n, vec3 v) {
  float nDotV = clamp(abs(dot(n, v)), 1e-4, 1.0);
  vec3 f0 = mix(vec3(0.04), s.baseColor, s.metallic);
  vec3 cDiff = mix(s.baseColor, vec3(0.0), s.metallic);
  vec2 ab = textureLod(brdfLut, vec2(nDotV, s.roughness), 0.0).rg;
  // Roughness-dependent Fresnel (Fdez-Agüera 2019), single- and multiple-scattering terms.
  vec3 fr = max(vec3(1.0 - s.roughness), f0) - f0;
  vec3 kS = f0 + fr * pow(1.0 - nDotV, 5.0);
  vec3 fssEss = kS * ab.x + ab.y;
  float ems = 1.0 - (ab.x + ab.y);
  vec3 fAvg = f0 + (1.0 - f0) / 21.0;
  vec3 fmsEms = ems * fssEss * fAvg / (1.0 - fAvg * ems);
  vec3 kD = cDiff * (1.0 - fssEss + fmsEms);

  vec3 r = reflect(-v, n);
  float level = s.roughness * float(ENV_SPECULAR_LEVELS - 1);
  vec3 specular = textureLod(envSpecular, equirectUv(r), level).rgb * fssEss;
  vec3 irradiance = textureLod(envIrradiance, equirectUv(n), 0.0).rgb;
  vec3 diffuse = (fmsEms + kD) * irradiance;
  return (diffuse + specular) * s.occlusion * frame.environmentIntensity;
}
