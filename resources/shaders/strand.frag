#version 330 core
// Kajiya-Kay shading of a fibre from its tangent.
#ifdef RIBBON
in vec3 g_tangent;
in vec3 g_world;
in vec3 g_color;
#define T_IN g_tangent
#define W_IN g_world
#define C_IN g_color
#else
in vec3 v_tangent;
in vec3 v_world;
in vec3 v_color;
#define T_IN v_tangent
#define W_IN v_world
#define C_IN v_color
#endif
uniform vec3 u_eye;
uniform int u_lit;
out vec4 frag_color;

void main() {
  if (u_lit == 0) {
    frag_color = vec4(C_IN, 1.0);
    return;
  }
  vec3 t = normalize(T_IN);
  vec3 v = normalize(u_eye - W_IN);
  vec3 l = normalize(vec3(0.4, 0.8, 0.6));
  float tl = dot(t, l);
  float diffuse = sqrt(max(1.0 - tl * tl, 0.0));
  vec3 h = normalize(l + v);
  float th = dot(t, h);
  float spec = pow(sqrt(max(1.0 - th * th, 0.0)), 60.0);
  vec3 color = C_IN * (0.30 + 0.75 * diffuse) + vec3(0.18) * spec;
  frag_color = vec4(color, 1.0);
}
