#version 450
// Panel mesh: world-space positions and normals, offset for a moved-out sub-panel.
layout(location = 0) in vec3 in_position;  // mm
layout(location = 1) in vec3 in_normal;

layout(push_constant) uniform Push {
  mat4 mvp;
  vec4 albedo;     // rgb linear, a = wireframe darkness for the line pass
  vec4 offset;     // xyz mm
  vec4 key_dir;    // xyz unit, towards the key light
  vec4 to_viewer;  // xyz unit, towards the eye; w = 1 for the line pass
} pc;

layout(location = 0) out vec3 v_normal;

void main() {
  gl_Position = pc.mvp * vec4(in_position + pc.offset.xyz, 1.0);
  v_normal = in_normal;
}
