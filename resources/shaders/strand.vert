#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_tangent;
layout(location = 2) in float a_param;
layout(location = 3) in vec3 a_color;
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_view_proj;
uniform int u_color_mode;  // 0 uniform, 1 root to tip, 2 direction, 3 stored
uniform vec3 u_uniform_color;
uniform vec2 u_viewport;
uniform float u_point_size;
out vec3 v_tangent;
out vec3 v_world;
out vec3 v_color;
out vec3 v_view_position;
out vec3 v_view_tangent;

vec3 hue_to_rgb(float h) {
  vec3 k = clamp(abs(mod(h * 6.0 + vec3(0.0, 4.0, 2.0), 6.0) - 3.0) - 1.0, 0.0, 1.0);
  return k;
}

void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  vec3 tangent = normalize(mat3(u_model) * a_tangent);
  v_world = world.xyz;
  v_tangent = tangent;
  v_view_position = (u_view * world).xyz;
  v_view_tangent = mat3(u_view) * tangent;
  if (u_color_mode == 0) {
    v_color = u_uniform_color;
  } else if (u_color_mode == 1) {
    v_color = mix(vec3(0.95, 0.35, 0.10), vec3(0.15, 0.45, 0.95), a_param);
  } else if (u_color_mode == 2) {
    // Screen-space direction modulo pi as hue, in the orientation-map convention: angle 0 is a
    // vertical strand, pi/2 a horizontal one (pixel x right, y down).
    vec4 c0 = u_view_proj * world;
    vec4 c1 = u_view_proj * vec4(world.xyz + tangent * 1e-3, 1.0);
    vec2 d = (c1.xy / c1.w - c0.xy / c0.w) * u_viewport;
    float angle = atan(d.x, -d.y);
    if (angle < 0.0) angle += 3.14159265;
    if (angle >= 3.14159265) angle -= 3.14159265;
    v_color = hue_to_rgb(angle / 3.14159265);
  } else {
    v_color = a_color;
  }
  gl_PointSize = u_point_size;
  gl_Position = u_view_proj * world;
}
