#version 450
// The minimal program's fragment shader: the lab's one spot light, Blinn specular, inverse-square attenuation.
layout(set = 0, binding = 0) uniform Frame {
    mat4 viewProj;
    vec4 camera, lightPos, lightDir, params;
};
layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec3 vNormal;
layout(location = 0) out vec4 outColor;
void main() {
    vec3 N = normalize(vNormal), V = normalize(camera.xyz - vPosition);
    vec3 toLight = lightPos.xyz - vPosition;
    float d = length(toLight);
    vec3 L = toLight / d;
    float s = clamp((dot(-L, lightDir.xyz) - params.x) / (1.0 - params.x), 0.0, 1.0);
    float nDotL = max(dot(N, L), 0.0);
    float spec = nDotL > 0.0 ? pow(max(dot(N, normalize(L + V)), 0.0), params.y) : 0.0;
    vec3 color = vec3(params.z * 0.5) + s * s / (d * d) * (0.5 * nDotL + 0.5 * spec);
    outColor = vec4(color, 1.0);
}
