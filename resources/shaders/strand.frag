#version 330 core
#ifdef RIBBON
in vec3 g_color;
#define COLOR g_color
#else
in vec3 v_color;
#define COLOR v_color
#endif
out vec4 frag_color;
void main() { frag_color = vec4(COLOR, 1.0); }
