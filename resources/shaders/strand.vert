#version 330 core
// Strand vertices are shaded here (Kajiya-Kay from the tangent) rather than per fragment: strands
// are a pixel or two wide, and on a software rasteriser every varying costs setup per segment.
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
uniform vec3 u_eye;
uniform int u_lit;
out vec3 v_color;
#ifdef RIBBON
out vec3 v_view_position;
out vec3 v_view_tangent;
#endif

vec3 hue_to_rgb(float h) {
  return clamp(abs(mod(h * 6.0 + vec3(0.0, 4.0, 2.0), 6.0) - 3.0) - 1.0, 0.0, 1.0);
}

vec3 kajiya_kay(vec3 base, vec3 t, vec3 world) {
  vec3 v = normalize(u_eye - world);
  vec3 l = normalize(vec3(0.4, 0.8, 0.6));
  float tl = dot(t, l);
  float diffuse = sqrt(max(1.0 - tl * tl, 0.0));
  vec3 h = normalize(l + v);
  float th = dot(t, h);
  float spec = pow(sqrt(max(1.0 - th * th, 0.0)), 60.0);
  return base * (0.30 + 0.75 * diffuse) + vec3(0.18) * spec;
}

void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  vec3 tangent = normalize(mat3(u_model) * a_tangent);
  vec3 base;
  if (u_color_mode == 0) {
    base = u_uniform_color;
  } else if (u_color_mode == 1) {
    base = mix(vec3(0.95, 0.35, 0.10), vec3(0.15, 0.45, 0.95), a_param);
  } else if (u_color_mode == 2) {
    // Screen-space direction modulo pi as hue, in the orientation-map convention: angle 0 is a
    // vertical strand, pi/2 a horizontal one (pixel x right, y down).
    vec4 c0 = u_view_proj * world;
    vec4 c1 = u_view_proj * vec4(world.xyz + tangent * 1e-3, 1.0);
    vec2 d = (c1.xy / c1.w - c0.xy / c0.w) * u_viewport;
    float angle = atan(d.x, -d.y);
    if (angle < 0.0) angle += 3.14159265;
    if (angle >= 3.14159265) angle -= 3.14159265;
    base = hue_to_rgb(angle / 3.14159265);
  } else {
    base = a_color;
  }
  v_color = u_lit == 1 ? kajiya_kay(base, tangent, world.xyz) : base;
#ifdef RIBBON
  v_view_position = (u_view * world).xyz;
  v_view_tangent = mat3(u_view) * tangent;
#endif
  gl_PointSize = u_point_size;
  gl_Position = u_view_proj * world;
}
