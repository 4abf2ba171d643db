// Occupancy proxies: depth only (render/passes/Passes.h, ProxyPass). No colour: the depth test
// keeps the nearest (or farthest) face, and the extraction pass reads its depth.
#version 450 core

void main() {}
