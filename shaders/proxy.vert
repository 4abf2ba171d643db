// Occupancy proxies (render/passes/Passes.h, ProxyPass): the faces between one layer's occupied
// coarse cells and the empty ones, in LPS mm, drawn depth only.
// In:  aPosition (LPS); uViewProjection (LPS -> clip, the proxies' near and far planes).
#version 450 core

layout(location = 0) in vec3 aPosition;

uniform mat4 uViewProjection;

void main() { gl_Position = uViewProjection * vec4(aPosition, 1.0); }
