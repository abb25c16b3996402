// Resources shared by every scene stage: set 0 per frame, set 1 per material, push constants per draw.
layout(set = 0, binding = SCENE_BINDING_FRAME) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = SCENE_BINDING_ENV_SPECULAR) uniform sampler2D envSpecular;
layout(set = 0, binding = SCENE_BINDING_ENV_IRRADIANCE) uniform sampler2D envIrradiance;
layout(set = 0, binding = SCENE_BINDING_BRDF_LUT) uniform sampler2D brdfLut;

layout(set = 1, binding = MATERIAL_BINDING_UNIFORMS) uniform MaterialBlock { MaterialUniforms material; };
layout(set = 1, binding = MATERIAL_BINDING_BASE_COLOR) uniform sampler2D baseColorMap;
layout(set = 1, binding = MATERIAL_BINDING_METALLIC_ROUGHNESS) uniform sampler2D metallicRoughnessMap;
layout(set = 1, binding = MATERIAL_BINDING_NORMAL) uniform sampler2D normalMap;
layout(set = 1, binding = MATERIAL_BINDING_OCCLUSION) uniform sampler2D occlusionMap;
layout(set = 1, binding = MATERIAL_BINDING_EMISSIVE) uniform sampler2D emissiveMap;
layout(set = 1, binding = MATERIAL_BINDING_HEIGHT) uniform sampler2D heightMap;

layout(push_constant) uniform DrawBlock { DrawConstants draw; };
