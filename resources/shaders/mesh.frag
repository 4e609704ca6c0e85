#version 330 core
in vec3 v_normal;
in vec3 v_world;
flat in int v_label;
uniform vec3 u_eye;
uniform vec3 u_base_color;
uniform int u_label_colors;
uniform int u_tinted;  // u_base_color is the mesh's own display colour
uniform int u_wire;
uniform vec3 u_wire_color;
uniform float u_selected;
out vec4 frag_color;

vec3 label_color(int label) {
  if (label == 1) return vec3(0.85, 0.55, 0.35);  // scalp
  if (label == 2) return vec3(0.40, 0.26, 0.16);  // hair
  if (label == 3) return vec3(0.55, 0.62, 0.72);  // body
  if (label == 4) return vec3(0.86, 0.72, 0.62);  // face
  return u_base_color;
}

void main() {
  if (u_wire == 1) {
    frag_color = vec4(u_wire_color, 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye - v_world);
  if (dot(n, v) < 0.0) n = -n;
  vec3 key = normalize(vec3(0.4, 0.8, 0.6));
  vec3 fill = normalize(vec3(-0.6, 0.2, 0.3));
  float diffuse = 0.65 * max(dot(n, key), 0.0) + 0.25 * max(dot(n, fill), 0.0);
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.25;
  float ambient = 0.18 + 0.08 * n.y;
  vec3 base = u_label_colors == 1 ? label_color(v_label) : u_base_color;
  // A tinted mesh keeps its colour; with label colours on, its hair is marked over it.
  if (u_tinted == 1)
    base = (u_label_colors == 1 && v_label == 2) ? mix(u_base_color, label_color(2), 0.75)
                                                  : u_base_color;
  vec3 color = base * (ambient + diffuse) + vec3(rim);
  color = mix(color, vec3(1.0, 0.6, 0.2), 0.25 * u_selected);
  frag_color = vec4(color, 1.0);
}
