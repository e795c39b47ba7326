#version 450
// The minimal program's fragment shader: the lab's formula for its one spot light, written out the way the lab
// writes it, RGB throughout: Ke + Ia*Ka + f_att * spot * I * (Kd max(N.L, 0) + Ks (N.H)^n). None of phonglab's
// guards, effect switches, light loop or light lists: this is the floor phonglab's generality is measured on.
layout(set = 0, binding = 0) uniform Frame {
    mat4 viewProj;
    vec4 camera;      // xyz: eye
    vec4 lightPos;    // xyz: position; w: cos(cut-off)
    vec4 lightDir;    // xyz: unit direction the spot shines along
    vec4 lightColor;  // rgb: color * intensity
    vec4 attenuation; // kc, kl, kq
    vec4 ambient;     // rgb: Ia
    vec4 emissive, ka, kd, ks; // the material; ks.w: shininess
};
layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec3 vNormal;
layout(location = 0) out vec4 outColor;
void main() {
    vec3 N = normalize(vNormal), V = normalize(camera.xyz - vPosition);
    vec3 toLight = lightPos.xyz - vPosition;
    float d = length(toLight);
    vec3 L = toLight / d;
    float att = 1.0 / (attenuation.x + attenuation.y * d + attenuation.z * d * d);
    float s = clamp((dot(-L, lightDir.xyz) - lightPos.w) / (1.0 - lightPos.w), 0.0, 1.0);
    float nDotL = max(dot(N, L), 0.0);
    float spec = nDotL > 0.0 ? pow(max(dot(N, normalize(L + V)), 0.0), ks.w) : 0.0;
    vec3 color = emissive.rgb + ambient.rgb * ka.rgb + att * s * s * lightColor.rgb * (kd.rgb * nDotL + ks.rgb * spec);
    outColor = vec4(color, 1.0);
}
