#version 450
// The minimal program's vertex shader: world position and normal to the fragment shader.
layout(set = 0, binding = 0) uniform Frame {
    mat4 viewProj;
}; // the rest of the block is the fragment shader's
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 0) out vec3 vPosition;
layout(location = 1) out vec3 vNormal;
void main() {
    gl_Position = viewProj * vec4(inPosition, 1.0);
    vPosition = inPosition;
    vNormal = inNormal;
}
