#version 330

// Input
in vec3 world_position;
in vec3 world_normal;

// Uniforms for light properties
uniform vec3 light_direction;
uniform vec3 light_position;
uniform vec3 eye_position;

uniform float material_kd;
uniform float material_ks;
uniform int material_shininess;

// Uniforms of this solution's own: grade and view infer what they mean from how they are used here (a switch
// compared with 1, a cut-off given to cos(), an attenuation by its name; docs/lab-shaders.md)
uniform int spot_on;
uniform float cut_off;
uniform vec3 light_attenuation;

uniform vec3 object_color;

// Output
layout(location = 0) out vec4 out_color;

void main()
{
    vec3 N = normalize(world_normal);
    vec3 L = normalize(light_position - world_position);
    vec3 V = normalize(eye_position - world_position);
    vec3 H = normalize(L + V);

    float ambient_light = 0.25;
    float diffuse_light = material_kd * max(dot(N, L), 0.0);
    float specular_light = 0.0;

    // No specular where there is no diffuse: the light is behind the surface.
    if (diffuse_light > 0.0)
    {
        specular_light = material_ks * pow(max(dot(N, H), 0.0), float(material_shininess));
    }

    float d = distance(light_position, world_position);
    float attenuation = 1.0 / (light_attenuation.x + light_attenuation.y * d + light_attenuation.z * d * d);

    float light = 0.0;
    if (spot_on == 1)
    {
        float spot_light = dot(-L, light_direction);
        float spot_light_limit = cos(cut_off);
        if (spot_light > spot_light_limit)
        {
            // Quadratic falloff from the cone's axis to its edge.
            float linear_att = (spot_light - spot_light_limit) / (1.0 - spot_light_limit);
            float light_att_factor = linear_att * linear_att;
            light = attenuation * light_att_factor * (diffuse_light + specular_light);
        }
    }
    else
    {
        light = attenuation * (diffuse_light + specular_light);
    }

    out_color = vec4(object_color * (ambient_light + light), 1.0);
}
