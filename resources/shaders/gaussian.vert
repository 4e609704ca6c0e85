#version 330 core
// One strand-bound Gaussian (seed 001 eq. 5) per quad of four vertices, splatted as a
// screen-aligned quad that bounds 3σ of its projected 2D Gaussian. Vertex 4k + c is corner c of
// the k-th splat in back-to-front order; the order and the segment data sit in buffer textures, so
// a new depth order costs 4 bytes per splat. (Instancing the quad instead is much slower on
// llvmpipe, which runs its vertex pipeline once per instance; docs/gaussian-strands.md.)
// The covariance maths matches render/gaussian_splats.cpp (its reference, tested on the CPU).
uniform usamplerBuffer u_order;     // splat k -> segment index
uniform usamplerBuffer u_segments;  // per segment: (centre.xyz, param), (half axis.xyz, rgba8)
uniform mat4 u_model;
uniform mat4 u_view_proj;
uniform vec2 u_viewport;  // pixels
uniform float u_radius;   // hair radius r, metres (world)
uniform int u_mip;        // 1: Σ2D + s·I with opacity compensation (eq. 9); 0: raw Σ2D
uniform float u_mip_s;    // s, pixels²
uniform int u_color_mode;  // 0 uniform, 1 root to tip, 2 direction, 3 stored
uniform vec3 u_uniform_color;
uniform vec3 u_eye;
uniform int u_lit;
noperspective out vec2 v_q;  // offset from the centre in units of σ along the ellipse axes
flat out vec3 v_color;
flat out float v_opacity;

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

void cull() {
  // Outside the clip volume: the quad is dropped before rasterisation.
  gl_Position = vec4(0.0, 0.0, 2.0, 1.0);
  v_q = vec2(0.0);
  v_color = vec3(0.0);
  v_opacity = 0.0;
}

void main() {
  int base_texel = int(texelFetch(u_order, gl_VertexID >> 2).x) * 2;
  uvec4 t0 = texelFetch(u_segments, base_texel);
  uvec4 t1 = texelFetch(u_segments, base_texel + 1);
  vec4 world = u_model * vec4(uintBitsToFloat(t0.xyz), 1.0);
  float param = uintBitsToFloat(t0.w);
  vec3 axis = mat3(u_model) * uintBitsToFloat(t1.xyz);
  vec4 clip = u_view_proj * world;
  if (clip.w <= 1e-6) {
    cull();
    return;
  }
  // Pixel Jacobian of the perspective projection at the centre, with respect to the world point
  // (J·W of 3D Gaussian Splatting, for any projection matrix): rows for x and y, pixels per metre.
  vec2 ndc = clip.xy / clip.w;
  vec3 row_x = vec3(u_view_proj[0][0], u_view_proj[1][0], u_view_proj[2][0]);
  vec3 row_y = vec3(u_view_proj[0][1], u_view_proj[1][1], u_view_proj[2][1]);
  vec3 row_w = vec3(u_view_proj[0][3], u_view_proj[1][3], u_view_proj[2][3]);
  vec3 jx = (0.5 * u_viewport.x / clip.w) * (row_x - ndc.x * row_w);
  vec3 jy = (0.5 * u_viewport.y / clip.w) * (row_y - ndc.y * row_w);
  // Σ = a aᵀ + r² (I − d dᵀ) is R S Sᵀ Rᵀ with S = (|a|, r, r) and R taking x onto d = a / |a|.
  float len = length(axis);
  vec3 d = len > 0.0 ? axis / len : vec3(1.0, 0.0, 0.0);
  vec2 ta = vec2(dot(jx, axis), dot(jy, axis));
  vec2 td = vec2(dot(jx, d), dot(jy, d));
  float r2 = u_radius * u_radius;
  float sxx = ta.x * ta.x + r2 * (dot(jx, jx) - td.x * td.x);
  float sxy = ta.x * ta.y + r2 * (dot(jx, jy) - td.x * td.y);
  float syy = ta.y * ta.y + r2 * (dot(jy, jy) - td.y * td.y);
  float opacity = 1.0;
  if (u_mip == 1) {
    float det = max(sxx * syy - sxy * sxy, 0.0);
    sxx += u_mip_s;
    syy += u_mip_s;
    float det_filtered = sxx * syy - sxy * sxy;
    opacity = det_filtered > 0.0 ? sqrt(det / det_filtered) : 0.0;
  }
  // Eigen decomposition of the symmetric 2 x 2 (closed form, as splat_semi_axes).
  float mid = 0.5 * (sxx + syy);
  float rad = sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  float l1 = max(mid + rad, 0.0), l2 = max(mid - rad, 0.0);
  vec2 e1 = abs(sxy) > 1e-12 * max(1.0, abs(mid)) ? normalize(vec2(l1 - syy, sxy))
                                                   : (sxx >= syy ? vec2(1.0, 0.0) : vec2(0.0, 1.0));
  vec2 e2 = vec2(-e1.y, e1.x);
  if (opacity < 1.0 / 255.0 || !(l1 > 0.0)) {
    cull();
    return;
  }
  // Triangle strip corners (-1,-1), (1,-1), (-1,1), (1,1), at ±3σ.
  vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1)) * 2.0 - 1.0;
  vec2 q = 3.0 * corner;
  vec2 offset_px = q.x * sqrt(l1) * e1 + q.y * sqrt(l2) * e2;
  gl_Position = vec4((ndc + 2.0 * offset_px / u_viewport) * clip.w, clip.z, clip.w);
  v_q = q;
  v_opacity = opacity;

  vec3 base;
  if (u_color_mode == 0) {
    base = u_uniform_color;
  } else if (u_color_mode == 1) {
    base = mix(vec3(0.95, 0.35, 0.10), vec3(0.15, 0.45, 0.95), param);
  } else if (u_color_mode == 2) {
    // Screen direction modulo pi as hue, as strand.vert: angle 0 vertical, pi/2 horizontal
    // (pixel x right, y down; ta is y up).
    float angle = atan(ta.x, -ta.y);
    if (angle < 0.0) angle += 3.14159265;
    if (angle >= 3.14159265) angle -= 3.14159265;
    base = hue_to_rgb(angle / 3.14159265);
  } else {
    uint c = t1.w;
    base = (c >> 24) != 0u ? vec3(uvec3(c, c >> 8, c >> 16) & 255u) / 255.0 : u_uniform_color;
  }
  v_color = u_lit == 1 ? kajiya_kay(base, d, world.xyz) : base;
}
