#!/usr/bin/env python3
# The one-line shader bugs of docs/testing.md's "One-line bugs the render tests catch": applies each
# alone, rebuilds build/, runs the tests meant to catch it, restores the file. Usage:
# scripts/shader-mutations.py [INDEX ...] (default: all). Takes about a minute per bug on lavapipe.
import subprocess, os, sys
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
env=dict(os.environ, VK_ICD_FILENAMES='/usr/share/vulkan/icd.d/lvp_icd.x86_64.json', XDG_RUNTIME_DIR='/tmp', VKDEMO_VALIDATE='1')
M=[
 ("seed frame: B' = cross(N,T') without w","shaders/scene.frag.glsl","    b = w * cross(n, t);","    b = cross(n, t);","TechniqueTest.Shading*"),
 ("interpolated frame: B = cross(N,T) without w","shaders/scene.frag.glsl","    b = w * cross(inNormal, inTangent.xyz);","    b = cross(inNormal, inTangent.xyz);","TechniqueTest.Shading*"),
 ("POM without its final linear refinement","shaders/include/pom.glsl","  if (!refine) return ReliefHit(cur, curDepth);","  return ReliefHit(cur, curDepth);","TechniqueTest.Each*"),
 ("every patch edge gets the patch's max level","shaders/displace.tesc.glsl","    gl_TessLevelOuter[0] = e0;\n    gl_TessLevelOuter[1] = e1;\n    gl_TessLevelOuter[2] = e2;","    gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = max(e0, max(e1, e2));","RenderTest.DisplacementCovers*"),
 ("normal decode without 2c-1","shaders/scene.frag.glsl","normalize((2.0 * texel.rgb - 1.0) * vec3","normalize((texel.rgb) * vec3","TechniqueTest.Shading*"),
 ("T and B swapped in the tangent-to-world matrix","shaders/scene.frag.glsl","mat3 tbn = mat3(t, b, tn);","mat3 tbn = mat3(b, t, tn);","TechniqueTest.Shading*"),
 ("world-to-tangent without the transpose","shaders/scene.frag.glsl","mat3 toTangent = transpose(mat3(normalize(t), normalize(b), n));","mat3 toTangent = mat3(normalize(t), normalize(b), n);","TechniqueTest.Each*"),
 ("tangentToUv without the t flip","shaders/include/relief.glsl","return vec2(t.x, -t.y) / worldPerUv();","return vec2(t.x, t.y) / worldPerUv();","TechniqueTest.Each*"),
 ("parallax shift of the wrong sign","shaders/include/parallax.glsl","return uv + tangentToUv(-viewTs.xy * d);","return uv + tangentToUv(viewTs.xy * d);","TechniqueTest.Each*"),
 ("parallax depth h instead of 1-h","shaders/include/relief.glsl","float depthAt(vec2 uv, vec2 dx, vec2 dy) { return 1.0 - textureGrad(heightMap, uv, dx, dy).r; }","float depthAt(vec2 uv, vec2 dx, vec2 dy) { return textureGrad(heightMap, uv, dx, dy).r; }","TechniqueTest.Each*"),
 ("POM refinement weight before/denom","shaders/include/pom.glsl","float w = abs(denom) > 1e-6 ? after / denom : 0.0;","float w = abs(denom) > 1e-6 ? before / denom : 0.0;","TechniqueTest.Each*"),
 ("bump: t gradient of the wrong sign","shaders/include/bump.glsl","return normalize(vec3(-k.x * hs, k.y * ht, 1.0));","return normalize(vec3(-k.x * hs, -k.y * ht, 1.0));","RenderTest.BumpMatches*"),
 ("displacement: tangent w dropped in the evaluation shader","shaders/displace.tese.glsl","w.z * inTangent[2].xyz, inTangent[0].w);","w.z * inTangent[2].xyz, 1.0);","TechniqueTest.Shading*"),
 ("displacement upward, D*(1-h)","shaders/displace.tese.glsl","p += n * (frame.relief.x * (h - 1.0));","p += n * (frame.relief.x * (1.0 - h));","TechniqueTest.Each*"),
 ("no horizon: light from below the surface","shaders/scene.frag.glsl","  float horizon = clamp(geometricNl / max(geometricNlWidth, 1e-4) + 0.5, 0.0, 1.0);","  float horizon = 1.0;","LightingTest.*"),
 ("direct light without N.L","shaders/include/pbr.glsl","  return (diffuse + specular) * e * nDotL;","  return (diffuse + specular) * e;","LightingTest.*"),
 ("Smith visibility 1/s instead of 0.5/s","shaders/include/pbr.glsl","return s > 0.0 ? 0.5 / s : 0.0;","return s > 0.0 ? 1.0 / s : 0.0;","LightingTest.*"),
 ("height LOD one texel per vertex (the old choice)","shaders/displace.tese.glsl","return max(log2(texelsPerVertex) - 1.0, 0.0);","return max(log2(texelsPerVertex), 0.0);","TechniqueTest.Each*"),
 ("frustum cull ignores the displacement (corners only)","shaders/displace.tesc.glsl","inWorldPos[i] - normalize(inNormal[i]) * frame.relief.x","inWorldPos[i]","RenderTest.DisplacementCovers*"),
 ("normal-map mips: mean not renormalised","shaders/mips.comp.glsl","vec4(0.5 * m / len + 0.5, len)","vec4(0.5 * m + 0.5, len)","SpecularAaTest.*"),
 ("normal-map mips: length 1 instead of |n|","shaders/mips.comp.glsl","vec4(0.5 * m / len + 0.5, len)","vec4(0.5 * m / len + 0.5, 1.0)","SpecularAaTest.*"),
 ("normal-map mips: the children's lengths ignored","shaders/mips.comp.glsl","n * (c.a / len)","n / len","SpecularAaTest.*"),
 ("Toksvig at level 0 too: |n| from the filtered rgb","shaders/scene.frag.glsl","toksvigRoughness(s.roughness, texel.a, material.pbr.z)","toksvigRoughness(s.roughness, length(2.0 * texel.rgb - 1.0), material.pbr.z)","SpecularAaTest.*"),
 ("Toksvig with 1 instead of |n|","shaders/include/pbr.glsl","float variance = (1.0 - meanLength)","float variance = (1.0 - 0.0 * meanLength)","SpecularAaTest.*"),
 ("Toksvig on alpha instead of alpha squared","shaders/include/pbr.glsl","min(alpha * alpha + variance, 1.0)","min(alpha + variance, 1.0)","SpecularAaTest.*"),
 ("bump left out of specular anti-aliasing","shaders/scene.frag.glsl","if (MODE != MODE_DIFFUSE && frame.relief.y > 0.5)","if (MODE != MODE_DIFFUSE && MODE != MODE_BUMP && frame.relief.y > 0.5)","SpecularAaTest.*"),
]
only = sys.argv[1:]
for idx,(name,f,old,new,flt) in enumerate(M):
    if only and str(idx) not in only: continue
    p=os.path.join(root,f); src=open(p).read()
    if old not in src: print(f"[{idx}] {name}: PATTERN NOT FOUND", flush=True); continue
    open(p,'w').write(src.replace(old,new,1))
    try:
        b=subprocess.run("cmake --build build -j2",shell=True,cwd=root,capture_output=True,text=True)
        if b.returncode: print(f"[{idx}] {name}: BUILD FAILED {b.stdout[-500:]}", flush=True); continue
        r=subprocess.run(f"build/tests/vkdemo_tests --gtest_filter='{flt}'",shell=True,cwd=root,env=env,capture_output=True,text=True)
        failed=[l for l in r.stdout.splitlines() if l.startswith('[  FAILED  ]') and '(' in l]
        print(f"[{idx}] {name}: {'CAUGHT by '+'; '.join(x.split(']')[1].split('(')[0].strip() for x in failed) if r.returncode else 'NOT CAUGHT by '+flt}", flush=True)
    finally:
        open(p,'w').write(src)
subprocess.run("cmake --build build -j2",shell=True,cwd=root,capture_output=True)
print("done", flush=True)
