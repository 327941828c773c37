#version 450
// Clay studio material: warm diffuse key light, cool fill, soft sky/ground ambient, faint rim and a broad
// low specular. Two-sided: a back face is lit with its flipped normal, so open scans read from behind.
layout(location = 0) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

layout(push_constant) uniform Push {
  mat4 mvp;
  vec4 albedo;
  vec4 offset;
  vec4 key_dir;
  vec4 to_viewer;
} pc;

void main() {
  if (pc.to_viewer.w > 0.5) {  // wireframe pass
    out_color = vec4(0.16, 0.17, 0.19, 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  vec3 v = normalize(pc.to_viewer.xyz);
  if (dot(n, v) < 0.0) n = -n;
  vec3 l = normalize(pc.key_dir.xyz);
  vec3 fill = normalize(v - 0.6 * l);
  float key = max(dot(n, l), 0.0);
  float fil = max(dot(n, fill), 0.0);
  vec3 h = normalize(l + v);
  float spec = pow(max(dot(n, h), 0.0), 24.0) * 0.12;
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.10;
  float hemi = 0.5 + 0.5 * dot(n, normalize(l + v));
  vec3 base = pc.albedo.rgb;
  vec3 lin = base * (0.90 * key * vec3(1.0, 0.97, 0.92) + 0.22 * fil * vec3(0.85, 0.90, 1.0) + 0.12 * hemi)
           + vec3(spec + rim);
  out_color = vec4(pow(clamp(lin, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
}
