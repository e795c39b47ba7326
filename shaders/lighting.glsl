// lighting.glsl — the lab's lighting formula (docs/lighting.md), the one place it lives on the GPU.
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
bool effect(int bit) { return ((PL_SPECIALIZED ? PL_SPECIALIZED_EFFECTS : frame.options.z) & bit) != 0; }

// x^n with 0^0 = 1, and no pow() result of a negative base or of 0^0 (both undefined in GLSL) ever used.
// Selects rather than branches: a SIMD rasterizer such as lavapipe runs both sides of a branch anyway.
real powz(real x, real n) { return n == real(0.0) ? real(1.0) : x <= real(0.0) ? real(0.0) : rpow(x, n); }

// The contribution of one light at point P with unit normal N, seen along unit V, added to its two parts:
// f_att w spot I Kd max(N.L, 0) to `diffuse` and f_att w spot I Ks lum spec to `specular`.
void shadeLight(LightData light, rvec3 P, rvec3 N, rvec3 V, rvec3 Kd, rvec3 Ks, real shininess, inout rvec3 diffuse,
                inout rvec3 specular) {
    int type = int(PL_LIGHT_TYPE(light));
    bool positional = effect(PL_EFFECT_POINT) || effect(PL_EFFECT_SPOT);
    rvec3 S = rvec3(light.direction.xyz);
    rvec3 L;
    real attenuation = real(1.0), window = real(1.0), spot = real(1.0);
    if (effect(PL_EFFECT_DIRECTIONAL) && (type == PL_LIGHT_DIRECTIONAL || !positional)) {
        L = -S;
    } else {
        rvec3 toLight = rvec3(light.position.xyz) - P;
        real d = length(toLight);
        L = toLight * (real(1.0) / max(d, real(PL_GUARD_DISTANCE))); // a light on the surface: L = 0, no diffuse or specular
        if (effect(PL_EFFECT_ATTENUATION)) { // off only when every light has [1, 0, 0]: f_att = 1 exactly
            rvec3 k = rvec3(light.attenuation.xyz);
            real kqd2 = k.z * d * d; // the inverse-square law, glTF's default, needs nothing more
            attenuation = real(1.0) / max(effect(PL_EFFECT_ATTENUATION_KC_KL) ? k.x + k.y * d + kqd2 : kqd2, real(PL_GUARD_DENOMINATOR));
        }
        real range = real(PL_LIGHT_RANGE(light));
        if (effect(PL_EFFECT_RANGE) && range > real(0.0)) {
            real r = d / range;
            window = clamp(real(1.0) - (r * r) * (r * r), real(0.0), real(1.0));
        }
        if (effect(PL_EFFECT_SPOT) && (type == PL_LIGHT_SPOT || !effect(PL_EFFECT_POINT))) {
            // (cos - cos(outer)) / max(cos(inner) - cos(outer), PL_GUARD_DENOMINATOR), the scale computed on the host; inner = 0
            // makes this the lab's ((cos - cos(cutoff)) / (1 - cos(cutoff)))^2
            real cosOuter = real(PL_LIGHT_COS_OUTER(light)), falloffScale = real(PL_LIGHT_FALLOFF_SCALE(light));
            real s = clamp((dot(-L, S) - cosOuter) * falloffScale, real(0.0), real(1.0));
            spot = s * s;
        }
    }
    real nDotL = dot(N, L);
    real spec = real(0.0);
    if (effect(PL_EFFECT_SPECULAR)) {
        if ((PL_SPECIALIZED ? PL_SPECIALIZED_SPECULAR_MODEL : frame.options.y) == PL_SPECULAR_BLINN) {
            rvec3 H = L + V;
            real h = length(H);
            real blinn = powz(max(dot(N, H) * (real(1.0) / h), real(0.0)), shininess);
            spec = h < real(PL_GUARD_HALF_VECTOR) ? real(0.0) : blinn; // L = -V: no half vector
        } else {
            spec = powz(max(dot(reflect(-L, N), V), real(0.0)), shininess);
        }
        // lum: no specular where there is no diffuse. The gate sits at PL_GUARD_LUM, not 0, so that a light in the plane of
        // a flat surface (N.L exactly 0) does not switch the specular on and off with the rounding of the
        // interpolated position (docs/lighting.md).
        spec = nDotL > real(PL_GUARD_LUM) ? spec : real(0.0);
    }
    rvec3 scale = attenuation * window * spot * rvec3(light.intensity.rgb);
    diffuse += scale * Kd * max(nDotL, real(0.0));
    specular += scale * Ks * spec;
}

// The formula in the parts that textures treat differently (docs/scenes.md): `ambient` = Ia Ka, which an
// occlusion texel scales, `lit` = sum f I Kd max(N.L, 0), both of which a base color texel multiplies as
// COLOR_0 does, and `specular` = sum f I Ks lum spec, which it does not. color = Ke + ambient + lit + specular
// without textures; an unlit material's lit part is its Kd.
void shadeParts(vec3 position, vec3 normal, vec3 vertexColor, out vec3 ambientPart, out vec3 lit,
                out vec3 specularPart) {
    rvec3 P = rvec3(position), N = rvec3(normal);
    if (!effect(PL_EFFECT_VERTEX_COLOR)) vertexColor = vec3(1.0); // exactly what COLOR_0 holds then
    rvec3 Kd = rvec3(material.diffuse.rgb * vertexColor);
    specularPart = vec3(0.0);
    ambientPart = vec3(0.0);
    if (effect(PL_EFFECT_UNLIT) && (PL_MATERIAL_FLAGS(material) & PL_MATERIAL_UNLIT) != 0) {
        lit = vec3(Kd);
        return;
    }
    rvec3 Ka = rvec3(material.ambient.rgb * vertexColor);
    rvec3 toEye = rvec3(frame.camera.xyz) - P;
    real eyeDistance = length(toEye);
    rvec3 V = eyeDistance > real(0.0) ? toEye * (real(1.0) / eyeDistance) : N;
    ambientPart = effect(PL_EFFECT_AMBIENT) ? vec3(rvec3(frame.ambient.rgb) * Ka) : vec3(0.0);
    rvec3 diffuse = rvec3(0.0);
    rvec3 specular = rvec3(0.0);
    // The scene's light count bounds (and in specialized pipelines unrolls) the loop. A draw's light list skips
    // only lights whose every term is exactly zero for it. Without lists (few lights, or every light reaching
    // every draw) the lights are read in order, at indices the compiler knows.
    int lightCount = PL_SPECIALIZED ? PL_SPECIALIZED_LIGHT_COUNT : frame.options.x;
    rvec3 Ks = rvec3(material.specular.rgb);
    real shininess = real(PL_MATERIAL_SHININESS(material));
    if (effect(PL_EFFECT_LIGHT_LISTS)) {
        int list = PL_MATERIAL_LIGHT_LIST(material), listed = int(lightList[list]);
        for (int i = 0; i < lightCount && i < listed; ++i)
            shadeLight(lights[lightList[list + 1 + i]], P, N, V, Kd, Ks, shininess, diffuse, specular);
    } else {
        for (int i = 0; i < lightCount; ++i)
            shadeLight(lights[i], P, N, V, Kd, Ks, shininess, diffuse, specular);
    }
    lit = vec3(diffuse);
    specularPart = vec3(specular);
}

// Ke, which an emissive texel multiplies; none for unlit materials (KHR_materials_unlit: the base color only).
vec3 emission() {
    bool unlit = effect(PL_EFFECT_UNLIT) && (PL_MATERIAL_FLAGS(material) & PL_MATERIAL_UNLIT) != 0;
    return effect(PL_EFFECT_EMISSIVE) && !unlit ? material.emissive.rgb : vec3(0.0);
}
