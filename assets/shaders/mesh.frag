#version 330 core
// Per-fragment shading: smooth normals, except where they turn far from the face (a cut's cap meets
// the bone at a sharp edge), there the face's own normal. A headlight and a key light from above.
in vec3 vWorld;
in vec3 vNormal;
uniform vec3 uColour;     // linear RGB
uniform vec3 uEye;        // camera position, mm
uniform vec3 uKeyLight;   // unit direction towards the key light
uniform float uHighlight; // 1 for the selected fragment
out vec4 fragColour;
void main() {
  vec3 faceNormal = normalize(cross(dFdx(vWorld), dFdy(vWorld)));
  vec3 toEye = normalize(uEye - vWorld);
  if (dot(faceNormal, toEye) < 0.0) faceNormal = -faceNormal;
  vec3 n = normalize(vNormal);
  if (dot(n, toEye) < 0.0) n = -n;
  if (dot(n, faceNormal) < 0.6) n = faceNormal;
  float head = max(dot(n, toEye), 0.0);
  float key = max(dot(n, uKeyLight), 0.0);
  vec3 halfway = normalize(uKeyLight + toEye);
  float specular = pow(max(dot(n, halfway), 0.0), 40.0);
  vec3 colour = uColour * (0.18 + 0.52 * head + 0.38 * key) + vec3(0.12 * specular);
  float rim = pow(1.0 - head, 2.0);
  // The selected fragment keeps its own colour, brightened, with an orange rim.
  colour = mix(colour * (1.0 + 0.15 * uHighlight), vec3(1.0, 0.55, 0.05), uHighlight * (0.1 + 0.8 * rim));
  fragColour = vec4(pow(clamp(colour, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
}
