#version 330

// A lab 08 solution in the lab framework's style, as students write it (docs/lab-shaders.md): phonglab
// compiles it with glslang's relaxed Vulkan rules and fills these uniforms by name.

// Input
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_texture_coord;

// Uniform properties
uniform mat4 Model;
uniform mat4 View;
uniform mat4 Projection;

// Output
out vec3 world_position;
out vec3 world_normal;

void main()
{
    world_position = (Model * vec4(v_position, 1.0)).xyz;
    world_normal = normalize(mat3(Model) * v_normal);
    gl_Position = Projection * View * Model * vec4(v_position, 1.0);
}
