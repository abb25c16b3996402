// Blinn-Phong with one directional light and ambient, in world space.
vec3 shade(vec3 albedo, vec3 n, vec3 geometricN, vec3 l, vec3 v, float shadow) {
  // The light must also reach the mesh itself: a mapped normal can face a light that the
  // underlying surface faces away from; fade with the geometric term to avoid lit backs.
  float facing = smoothstep(-0.05, 0.15, dot(geometricN, l));
  float diffuse = max(dot(n, l), 0.0);
  vec3 h = normalize(l + v);
  float specular = diffuse > 0.0 ? pow(max(dot(n, h), 0.0), 48.0) : 0.0;
  float lit = shadow * facing;
  return albedo * (0.12 + 0.88 * diffuse * lit) + vec3(0.18) * specular * lit;
}
