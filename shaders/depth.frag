#version 330 core
// Shadow casters write depth only.
void main() {}
