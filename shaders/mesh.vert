// Mesh layers: triangles in LPS mm projected with the ray-caster's pinhole camera.
// In:  aPosition, aNormal (LPS); uViewProjection (LPS -> clip).
// Out: vPosition, vNormal in LPS for the fragment stage.
#version 450 core

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;

uniform mat4 uViewProjection;

out vec3 vPosition;
out vec3 vNormal;

void main() {
    vPosition = aPosition;
    vNormal = aNormal;
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
