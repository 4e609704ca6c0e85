#version 330 core
// View-aware ribbons (seed 000 eq. 11): each segment becomes a quad offset by the normal of its
// projection onto the camera plane, so the ribbon always faces the camera.
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
in vec3 v_color[];
in vec3 v_view_position[];
in vec3 v_view_tangent[];
uniform mat4 u_projection;
uniform float u_half_width;
out vec3 g_color;

void emit(int i, vec2 offset) {
  g_color = v_color[i];
  gl_Position = u_projection * vec4(v_view_position[i] + vec3(offset, 0.0), 1.0);
  EmitVertex();
}

void main() {
  vec2 d0 = v_view_tangent[0].xy, d1 = v_view_tangent[1].xy;
  vec2 seg = v_view_position[1].xy - v_view_position[0].xy;
  if (dot(d0, d0) < 1e-12) d0 = seg;
  if (dot(d1, d1) < 1e-12) d1 = seg;
  if (dot(d0, d0) < 1e-12 || dot(d1, d1) < 1e-12) return;
  vec2 n0 = normalize(vec2(-d0.y, d0.x)) * u_half_width;
  vec2 n1 = normalize(vec2(-d1.y, d1.x)) * u_half_width;
  emit(0, n0);
  emit(0, -n0);
  emit(1, n1);
  emit(1, -n1);
  EndPrimitive();
}
