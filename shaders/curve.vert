#version 450
// Screen-space-width polyline: each segment is a quad whose corners are offset in pixels.
layout(location = 0) in vec3 in_a;     // segment start, mm
layout(location = 1) in vec3 in_b;     // segment end, mm
layout(location = 2) in vec4 in_corner;  // x side (-1/+1), y end (0 = a, 1 = b), z width px
layout(location = 3) in vec4 in_color;

layout(push_constant) uniform Push {
  mat4 mvp;
  vec4 viewport;  // xy pixels, z depth pull towards the eye (NDC), w unused
} pc;

layout(location = 0) out vec4 v_color;

void main() {
  vec4 ca = pc.mvp * vec4(in_a, 1.0);
  vec4 cb = pc.mvp * vec4(in_b, 1.0);
  vec2 half_vp = 0.5 * pc.viewport.xy;
  vec2 sa = ca.xy / ca.w * half_vp;
  vec2 sb = cb.xy / cb.w * half_vp;
  vec2 d = sb - sa;
  float len = length(d);
  d = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 n = vec2(-d.y, d.x);
  bool at_b = in_corner.y > 0.5;
  vec4 c = at_b ? cb : ca;
  vec2 s = at_b ? sb : sa;
  float hw = 0.5 * in_corner.z;
  s += n * in_corner.x * hw + d * (at_b ? hw : -hw);
  c.xy = s / half_vp * c.w;
  c.z = max(c.z - pc.viewport.z * c.w, 0.0);
  gl_Position = c;
  v_color = in_color;
}
