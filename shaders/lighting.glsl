// lighting.glsl — the lab's lighting formula (spec section 1), the one place it lives on the GPU.
// Every shader variant includes this file; the guards of section 1 are here and nowhere else.
// Needs: FrameData frame, LightData lights[], MaterialPush material (see shared_types.h).

// Is an effect of the formula in play? A constant in specialized pipelines, a uniform in the uber one.
bool effect(int bit) { return ((PL_SPECIALIZED ? PL_SPEC_EFFECTS : frame.options.z) & bit) != 0; }

// x^n with 0^0 = 1 and never pow() of a negative base or of 0^0, both undefined in GLSL.
float powz(float x, float n) {
    if (n == 0.0) return 1.0;
    if (x <= 0.0) return 0.0;
    return pow(x, n);
}

// The contribution of one light at point P with unit normal N, seen along unit V.
vec3 shadeLight(LightData light, vec3 P, vec3 N, vec3 V, vec3 Kd, vec3 Ks, float shininess) {
    int type = int(light.position.w);
    bool positional = effect(PL_EFFECT_POINT) || effect(PL_EFFECT_SPOT);
    vec3 L;
    float attenuation = 1.0, window = 1.0, spot = 1.0;
    if (effect(PL_EFFECT_DIRECTIONAL) && (type == PL_LIGHT_DIRECTIONAL || !positional)) {
        L = -light.direction.xyz;
    } else {
        vec3 toLight = light.position.xyz - P;
        float d = length(toLight);
        L = toLight / max(d, 1e-6); // a light on the surface gives L = 0: no diffuse, no specular
        if (effect(PL_EFFECT_ATTENUATION)) { // off only when every light has [1, 0, 0]: f_att = 1 exactly
            vec3 k = light.attenuation.xyz;
            attenuation = 1.0 / max(k.x + k.y * d + k.z * d * d, 1e-4);
        }
        float range = light.direction.w;
        if (effect(PL_EFFECT_RANGE) && range > 0.0) {
            float r = d / range;
            window = clamp(1.0 - (r * r) * (r * r), 0.0, 1.0);
        }
        if (effect(PL_EFFECT_SPOT) && (type == PL_LIGHT_SPOT || !effect(PL_EFFECT_POINT))) {
            float cosOuter = light.intensity.w, cosInner = light.attenuation.w;
            // inner = 0 makes this the lab's ((cos - cos(cutoff)) / (1 - cos(cutoff)))^2
            float s = clamp((dot(-L, light.direction.xyz) - cosOuter) / max(cosInner - cosOuter, 1e-4), 0.0, 1.0);
            spot = s * s;
        }
    }
    float nDotL = dot(N, L);
    float spec = 0.0;
    if (effect(PL_EFFECT_SPECULAR) && nDotL > 0.0) { // no specular where there is no diffuse
        if (frame.options.y == PL_SPECULAR_BLINN) {
            vec3 H = L + V;
            float h = length(H);
            spec = h < 1e-6 ? 0.0 : powz(max(dot(N, H / h), 0.0), shininess);
        } else {
            spec = powz(max(dot(reflect(-L, N), V), 0.0), shininess);
        }
    }
    return attenuation * window * spot * light.intensity.rgb * (Kd * max(nDotL, 0.0) + Ks * spec);
}

// color = Ke + Ia*Ka + sum_i f_att * w * spot * I * (Kd max(N.L, 0) + Ks lum spec), with COLOR_0 scaling Kd and Ka.
vec3 shadePoint(vec3 P, vec3 N, vec3 vertexColor) {
    vec3 Kd = material.diffuse.rgb * vertexColor;
    if ((material.flags.x & PL_MATERIAL_UNLIT) != 0) return Kd;
    vec3 Ka = material.ambient.rgb * vertexColor;
    vec3 toEye = frame.camera.xyz - P;
    float eyeDistance = length(toEye);
    vec3 V = eyeDistance > 0.0 ? toEye / eyeDistance : N;
    vec3 color = effect(PL_EFFECT_EMISSIVE) ? material.emissive.rgb : vec3(0.0);
    if (effect(PL_EFFECT_AMBIENT)) color += frame.ambient.rgb * Ka;
    // The draw's light list holds at most the scene's light count, which bounds (and in specialized pipelines
    // unrolls) the loop; skipped lights are those whose every term is exactly zero for this object.
    int lightCount = PL_SPECIALIZED ? PL_SPEC_LIGHT_COUNT : frame.options.x;
    int list = material.flags.y, listed = int(lightList[list]);
    for (int i = 0; i < lightCount && i < listed; ++i)
        color += shadeLight(lights[lightList[list + 1 + i]], P, N, V, Kd, material.specular.rgb, material.specular.w);
    return color;
}
