#version 330 core
// alpha = opacity · exp(-½ dᵀ Σ⁻¹ d); v_q is d in σ units along the ellipse axes, so the quadratic
// form is |v_q|². Output is premultiplied for back-to-front "over" blending (ONE,
// ONE_MINUS_SRC_ALPHA).
noperspective in vec2 v_q;
flat in vec3 v_color;
flat in float v_opacity;
out vec4 frag_color;
void main() {
  float alpha = v_opacity * exp(-0.5 * dot(v_q, v_q));
  // Below one 8-bit step the splat changes nothing visible (the 3D Gaussian Splatting cut-off).
  if (alpha < 1.0 / 255.0) discard;
  frag_color = vec4(v_color * alpha, alpha);
}
