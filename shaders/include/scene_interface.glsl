// Resources shared by every scene stage.
layout(set = 0, binding = SCENE_BINDING_FRAME) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = SCENE_BINDING_ALBEDO) uniform sampler2D albedoMap;
layout(set = 0, binding = SCENE_BINDING_NORMALS) uniform sampler2D normalMap;
layout(set = 0, binding = SCENE_BINDING_HEIGHTS) uniform sampler2D heightMap;
layout(push_constant) uniform DrawBlock { DrawConstants draw; };
