// Full-screen triangle for the image-space passes.
// In:  gl_VertexID 0..2 (no vertex buffer).
// Out: vUv, texture coordinates in [0,1]^2 over the viewport (origin bottom-left, GL convention).
#version 450 core

out vec2 vUv;

void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    vUv = p;
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
