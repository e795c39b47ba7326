// lighting.glsl — the lab's lighting formula (spec section 1), the one place it lives on the GPU.
// Every shader variant includes this file; the guards of section 1 are here and nowhere else.
// Needs: FrameData frame, LightData lights[], MaterialPush material (see shared_types.h).

// The arithmetic precision of the formula: PL_PRECISION 32 (the default), 16 or 64. Inputs arrive as float and
// the result leaves as float; everything between is `real`. GLSL has no double pow(), so the float64 variant
// raises to the shininess in float: the one operation it does not carry in double.
#ifndef PL_PRECISION
#define PL_PRECISION 32
#endif
#if PL_PRECISION == 64
#define real double
#define rvec3 dvec3
#define rpow(x, n) real(pow(float(x), float(n)))
#elif PL_PRECISION == 16
#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require
#define real float16_t
#define rvec3 f16vec3
#define rpow(x, n) pow(x, n)
#else
#define real float
#define rvec3 vec3
#define rpow(x, n) pow(x, n)
#endif

// Is an effect of the formula in play? A constant in specialized pipelines, a uniform in the uber one.
bool effect(int bit) { return ((PL_SPECIALIZED ? PL_SPEC_EFFECTS : frame.options.z) & bit) != 0; }

// x^n with 0^0 = 1 and never pow() of a negative base or of 0^0, both undefined in GLSL.
real powz(real x, real n) {
    if (n == real(0.0)) return real(1.0);
    if (x <= real(0.0)) return real(0.0);
    return rpow(x, n);
}

// The contribution of one light at point P with unit normal N, seen along unit V.
rvec3 shadeLight(LightData light, rvec3 P, rvec3 N, rvec3 V, rvec3 Kd, rvec3 Ks, real shininess) {
    int type = int(light.position.w);
    bool positional = effect(PL_EFFECT_POINT) || effect(PL_EFFECT_SPOT);
    rvec3 S = rvec3(light.direction.xyz);
    rvec3 L;
    real attenuation = real(1.0), window = real(1.0), spot = real(1.0);
    if (effect(PL_EFFECT_DIRECTIONAL) && (type == PL_LIGHT_DIRECTIONAL || !positional)) {
        L = -S;
    } else {
        rvec3 toLight = rvec3(light.position.xyz) - P;
        real d = length(toLight);
        L = toLight / max(d, real(1e-6)); // a light on the surface gives L = 0: no diffuse, no specular
        if (effect(PL_EFFECT_ATTENUATION)) { // off only when every light has [1, 0, 0]: f_att = 1 exactly
            rvec3 k = rvec3(light.attenuation.xyz);
            attenuation = real(1.0) / max(k.x + k.y * d + k.z * d * d, real(1e-4));
        }
        real range = real(light.direction.w);
        if (effect(PL_EFFECT_RANGE) && range > real(0.0)) {
            real r = d / range;
            window = clamp(real(1.0) - (r * r) * (r * r), real(0.0), real(1.0));
        }
        if (effect(PL_EFFECT_SPOT) && (type == PL_LIGHT_SPOT || !effect(PL_EFFECT_POINT))) {
            real cosOuter = real(light.intensity.w), cosInner = real(light.attenuation.w);
            // inner = 0 makes this the lab's ((cos - cos(cutoff)) / (1 - cos(cutoff)))^2
            real s = clamp((dot(-L, S) - cosOuter) / max(cosInner - cosOuter, real(1e-4)), real(0.0), real(1.0));
            spot = s * s;
        }
    }
    real nDotL = dot(N, L);
    real spec = real(0.0);
    if (effect(PL_EFFECT_SPECULAR) && nDotL > real(0.0)) { // no specular where there is no diffuse
        if (frame.options.y == PL_SPECULAR_BLINN) {
            rvec3 H = L + V;
            real h = length(H);
            spec = h < real(1e-6) ? real(0.0) : powz(max(dot(N, H / h), real(0.0)), shininess);
        } else {
            spec = powz(max(dot(reflect(-L, N), V), real(0.0)), shininess);
        }
    }
    return attenuation * window * spot * rvec3(light.intensity.rgb) * (Kd * max(nDotL, real(0.0)) + Ks * spec);
}

// color = Ke + Ia*Ka + sum_i f_att * w * spot * I * (Kd max(N.L, 0) + Ks lum spec), with COLOR_0 scaling Kd and Ka.
vec3 shadePoint(vec3 position, vec3 normal, vec3 vertexColor) {
    rvec3 P = rvec3(position), N = rvec3(normal);
    rvec3 Kd = rvec3(material.diffuse.rgb * vertexColor);
    if ((material.flags.x & PL_MATERIAL_UNLIT) != 0) return vec3(Kd);
    rvec3 Ka = rvec3(material.ambient.rgb * vertexColor);
    rvec3 toEye = rvec3(frame.camera.xyz) - P;
    real eyeDistance = length(toEye);
    rvec3 V = eyeDistance > real(0.0) ? toEye / eyeDistance : N;
    rvec3 color = effect(PL_EFFECT_EMISSIVE) ? rvec3(material.emissive.rgb) : rvec3(0.0);
    if (effect(PL_EFFECT_AMBIENT)) color += rvec3(frame.ambient.rgb) * Ka;
    // The draw's light list holds at most the scene's light count, which bounds (and in specialized pipelines
    // unrolls) the loop; skipped lights are those whose every term is exactly zero for this object.
    int lightCount = PL_SPECIALIZED ? PL_SPEC_LIGHT_COUNT : frame.options.x;
    int list = material.flags.y, listed = int(lightList[list]);
    rvec3 Ks = rvec3(material.specular.rgb);
    real shininess = real(material.specular.w);
    for (int i = 0; i < lightCount && i < listed; ++i)
        color += shadeLight(lights[lightList[list + 1 + i]], P, N, V, Kd, Ks, shininess);
    return vec3(color);
}
