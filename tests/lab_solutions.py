"""Lab solutions for the grading tests, each made from phonglab's own (shaders/lab08) by literal edits: the
interpretations the lab allows, and one copy per known mistake. Every edit must apply, so a change to the
solution that breaks one fails loudly instead of testing the unchanged shader. Each folder carries its uniform
mappings in phonglab-uniforms.txt, as a class's solutions would for batch grading.

    python3 tests/lab_solutions.py SOURCE_DIR OUT_DIR   writes OUT_DIR/<name>/ for each, prints the names
"""
import sys
from pathlib import Path

# The uniforms phonglab's solution declares of its own, mapped to phonglab's quantities.
UNIFORMS = ["spot_on=spot", "cut_off=cutoff_rad", "light_attenuation=attenuation"]

ATTENUATION = "float attenuation = 1.0 / (light_attenuation.x + light_attenuation.y * d + light_attenuation.z * d * d);"
SPOT_LIGHT = "light = attenuation * light_att_factor * (diffuse_light + specular_light);"
POINT_LIGHT = "light = attenuation * (diffuse_light + specular_light);"

# name -> (fragment edits, the interpretation or mistake the grader must name, extra --uniform mappings)
INTERPRETATIONS = {
    "correct": ([], "Blinn, attenuation 1/(kc + kl d + kq d^2), ambient 0.25 object_color", []),
    "ambient-kd": ([("float ambient_light = 0.25;", "float ambient_light = 0.25 * material_kd;")],
                   "ambient 0.25 kd object_color", []),
    "inverse-square": ([(ATTENUATION, "float attenuation = 1.0 / (d * d);")], "attenuation 1/d^2", []),
    "no-attenuation": ([(ATTENUATION, "float attenuation = 1.0;")], "no attenuation", []),
    "phong": ([("pow(max(dot(N, H), 0.0), float(material_shininess))",
                "pow(max(dot(reflect(-L, N), V), 0.0), float(material_shininess))")], "Phong", []),
    "cos-cutoff": ([("float spot_light_limit = cos(cut_off);", "float spot_light_limit = cut_off;")],
                   "Blinn", ["cut_off=cos_cutoff"]),
}
MISTAKES = {
    "no-lum-gate": ([("if (diffuse_light > 0.0)", "if (true)")], "no lum gate", []),
    "linear-falloff": ([("float light_att_factor = linear_att * linear_att;", "float light_att_factor = linear_att;")],
                       "linear falloff", []),
    "degrees-to-cos": ([], "degrees to cos", ["cut_off=cutoff_deg"]),
    "cone-inverted": ([("if (spot_light > spot_light_limit)", "if (spot_light < spot_light_limit)")],
                      "cone inverted", []),
    "unnormalized-normal": ([("vec3 N = normalize(world_normal);", "vec3 N = world_normal;")],
                            "N not normalized", []),
    "light-to-surface": ([("normalize(light_position - world_position)", "normalize(world_position - light_position)")],
                         "L from the light", []),
    "attenuation-added": ([(SPOT_LIGHT, "light = light_att_factor * (attenuation + diffuse_light + specular_light);"),
                           (POINT_LIGHT, "light = attenuation + diffuse_light + specular_light;")],
                          "attenuation added", []),
    "per-vertex": (None, "per vertex", []),
}


# The lab's bonus, the full RGB model (docs/lab-shaders.md, "The bonus"): K_e, K_a, K_d and K_s as vec3, the
# source's and the ambient light's intensities as vec3, object_color gone; made from phonglab's solution too.
TO_BONUS = [
    ("uniform float material_kd;", "uniform vec3 material_ke;\nuniform vec3 material_ka;\nuniform vec3 material_kd;"),
    ("uniform float material_ks;", "uniform vec3 material_ks;"),
    ("uniform vec3 object_color;", "uniform vec3 light_intensity;\nuniform vec3 ambient_intensity;"),
    ("float ambient_light = 0.25;", "vec3 ambient_light = material_ka * ambient_intensity;"),
    ("float diffuse_light = material_kd * max(dot(N, L), 0.0);", "vec3 diffuse_light = material_kd * max(dot(N, L), 0.0);"),
    ("float specular_light = 0.0;", "vec3 specular_light = vec3(0.0);"),
    ("if (diffuse_light > 0.0)", "if (dot(N, L) > 0.0)"),
    ("float light = 0.0;", "vec3 light = vec3(0.0);"),
    ("out_color = vec4(object_color * (ambient_light + light), 1.0);",
     "out_color = vec4(material_ke + ambient_light + light_intensity * light, 1.0);"),
]
BONUS_OUT = "out_color = vec4(material_ke + ambient_light + light_intensity * light, 1.0);"
BONUS_AMBIENT = "vec3 ambient_light = material_ka * ambient_intensity;"
BONUS = {
    "bonus": ([], "the bonus's full RGB model, Blinn, attenuation 1/(kc + kl d + kq d^2)", []),
}
BONUS_MISTAKES = {
    "bonus-emissive-left-out": ([(BONUS_OUT, "out_color = vec4(ambient_light + light_intensity * light, 1.0);")],
                                "emissive left out", []),
    "bonus-ambient-from-source": ([(BONUS_AMBIENT, "vec3 ambient_light = material_ka * light_intensity;")],
                                  "ambient from the source", []),
    "bonus-ka-is-kd": ([(BONUS_AMBIENT, "vec3 ambient_light = material_kd * ambient_intensity;")],
                       "K_a replaced by K_d", []),
    "bonus-object-color-kept": ([("uniform vec3 light_intensity;", "uniform vec3 object_color;\nuniform vec3 light_intensity;"),
                                 (BONUS_OUT, "out_color = vec4(object_color * (material_ke + ambient_light + "
                                             "light_intensity * light), 1.0);")],
                                "object_color kept", []),
}


def edited(text, edits, name):
    for old, new in edits:
        if old not in text:
            raise SystemExit(f"lab_solutions.py: {name}: '{old}' is not in the solution any more")
        text = text.replace(old, new)
    return text


def per_vertex(vertex, fragment):
    """The whole fragment computation moved into the vertex shader, its color interpolated."""
    body = fragment[fragment.index("// Uniforms for light properties"):]
    body = body.replace("// Output\nlayout(location = 0) out vec4 out_color;\n\n", "")
    body = body.replace("void main()\n{", "vec3 shade(vec3 world_position, vec3 world_normal)\n{")
    body = edited(body, [("out_color = vec4(object_color * (ambient_light + light), 1.0);",
                          "return object_color * (ambient_light + light);")], "per-vertex")
    vs = edited(vertex, [("out vec3 world_normal;\n", "out vec3 world_normal;\nout vec3 vertex_color;\n"),
                         ("void main()\n{", body + "\nvoid main()\n{"),
                         ("    gl_Position", "    vertex_color = shade(world_position, world_normal);\n    gl_Position")],
                "per-vertex")
    fs = "#version 330\n\nin vec3 vertex_color;\n\nlayout(location = 0) out vec4 out_color;\n\n" \
         "void main()\n{\n    out_color = vec4(vertex_color, 1.0);\n}\n"
    return vs, fs


def write_all(source, out):
    lab = Path(source) / "shaders" / "lab08"
    vertex, fragment = (lab / "VertexShader.glsl").read_text(), (lab / "FragmentShader.glsl").read_text()
    bonus = edited(fragment, TO_BONUS, "bonus")
    made = {}
    for group, base in ((INTERPRETATIONS, fragment), (MISTAKES, fragment), (BONUS, bonus), (BONUS_MISTAKES, bonus)):
        for name, (edits, expect, uniforms) in group.items():
            folder = Path(out) / name
            folder.mkdir(parents=True, exist_ok=True)
            vs, fs = per_vertex(vertex, fragment) if edits is None else (vertex, edited(base, edits, name))
            (folder / "VertexShader.glsl").write_text(vs)
            (folder / "FragmentShader.glsl").write_text(fs)
            mapped = {u.split("=")[0]: u for u in UNIFORMS}
            mapped.update({u.split("=")[0]: u for u in uniforms})
            (folder / "phonglab-uniforms.txt").write_text("".join(m + "\n" for m in mapped.values()))
            made[name] = (folder, expect, list(mapped.values()))
    return made


if __name__ == "__main__":
    for name in write_all(sys.argv[1], sys.argv[2]):
        print(name)


# --- Solutions in the styles students write (docs/lab-shaders.md, "What is inferred"), written from scratch
# in the lab page's own code, not edited from phonglab's. None has a mapping file: the grader must infer what
# each uniform means. Each is built from options: the spot switch (its name, type and the value it is compared
# with), the cut-off's unit, the attenuation in point and in spot mode, the ambient constant, the specular
# model, the number of lights, and the mistake it makes on purpose.

STUDENT_VERTEX = """#version 330

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_texture_coord;

uniform mat4 Model;
uniform mat4 View;
uniform mat4 Projection;

out vec3 world_position;
out vec3 world_normal;

void main()
{
    world_position = (Model * vec4(v_position, 1)).xyz;
    world_normal = normalize(mat3(Model) * v_normal);
    gl_Position = Projection * View * Model * vec4(v_position, 1.0);
}
"""

# (declaration, the test that is true in spot mode)
SWITCHES = {
    "int-1": ("uniform int type_of_light;", "type_of_light == 1"),
    "int-0": ("uniform int light_mode;", "light_mode == 0"),
    "int-50": ("uniform int spot_mode;", "spot_mode == 50"),
    "bool": ("uniform bool is_spotlight;", "is_spotlight"),
    "float": ("uniform float spotLight;", "spotLight > 0.5"),
    "int-1-or-minus-1": ("uniform int use_spot;", "use_spot != -1"),
}
# (declaration, the cut-off's cosine as the shader computes it)
CUTOFFS = {
    "degrees": ("uniform float cut_off_angle;", "cos(radians(cut_off_angle))"),
    "radians": ("uniform float cutOff;", "cos(cutOff)"),
    "cosine": ("uniform float cos_limit;", "cos_limit"),
    "hard-coded": ("", "cos(radians(30.0))"),
    "radians-twice": ("uniform float angle;", "cos(radians(radians(angle)))"),
}
ATTENUATIONS = {
    "max-d2-1": "1.0 / max(d * d, 1.0)",
    "d2-plus-1": "1.0 / (d * d + 1.0)",
    "own-constants": "1.0 / (1.0 + 0.2 * d + 0.1 * d * d)",
    "none": "1.0",
}


def student(switch="int-1", cutoff="degrees", point_att="max-d2-1", spot_att=None, ambient="0.25",
            specular="blinn", mistake=None, lights=1, crlf=False):
    """A lab 08 fragment shader as students write it from the lab page; spot_att None drops the distance
    attenuation in spot mode, as the lab's own code does."""
    switch_decl, spot_test = SWITCHES[switch]
    cutoff_decl, cos_cut = CUTOFFS[cutoff]
    att = ATTENUATIONS[point_att]
    spot_attenuation = "1.0" if spot_att is None else ATTENUATIONS[spot_att]
    m = mistake or ""
    if lights == "array":
        decls = ("uniform vec3 light_position[2];\nuniform vec3 light_direction[2];\nuniform int is_spot_light[2];\n"
                 + cutoff_decl)
    else:
        decls = "uniform vec3 light_direction;\nuniform vec3 light_position;\n" + switch_decl + "\n" + cutoff_decl
        if lights == "second":
            decls += "\nuniform vec3 light_position2;"
    shininess = "30.0" if m == "shininess-hard-coded" else "material_shininess"
    gate = "dot(N, V) > 0.0" if m == "gate-on-v" else "diffuse > 0.0"
    if specular == "phong" or m == "reflect-sign":
        R = "reflect(L, N)" if m == "reflect-sign" else "reflect(-L, N)"
        spec = f"material_ks * pow(max(dot(V, {R}), 0.0), {shininess})"
    else:
        spec = f"material_ks * pow(max(dot(N, H), 0.0), {shininess})"
    spec_line = (f"float specular_light = {spec};" if m == "specular-shadowed"
                 else f"specular = {spec};")
    falloff = "pow(linear_att, 3.0)" if m == "falloff-cubed" else "pow(linear_att, 2)"
    lit = "(diffuse + specular)"
    spot_combine = (f"ambient_light + light_att_factor + {spot_attenuation} * {lit}" if m == "spot-added"
                    else f"ambient_light + light_att_factor * {spot_attenuation} * {lit}")
    outside = "0.0" if m == "no-ambient-outside" else "ambient_light"
    out = {"lighting-discarded": "vec4(object_color, 1.0)",
           "untinted": "vec4(object_color * ambient_light + (light - ambient_light), 1.0)",
           }.get(m, "vec4(object_color * light, 1.0)")
    toon = "    light = floor(light * 4.0) / 4.0;\n" if m == "toon" else ""
    extra = ("    light += material_kd * max(dot(N, normalize(vec3(-1.0, 1.0, -1.0))), 0.0);\n"
             if m == "extra-light" else "")

    def shade(pos, direction, test):
        return f"""    {{
        vec3 L = normalize({pos} - world_position);
        vec3 H = normalize(L + V);
        float diffuse = material_kd * max(dot(N, L), 0.0);
        float specular = 0.0;
        if ({gate})
        {{
            {spec_line}
        }}
        float d = distance({pos}, world_position);
        if ({test})
        {{
            float spot_light = dot(-L, {direction});
            float spot_light_limit = {cos_cut};
            if (spot_light > spot_light_limit)
            {{
                float linear_att = (spot_light - spot_light_limit) / (1.0 - spot_light_limit);
                float light_att_factor = {falloff};
                light += {spot_combine} - ambient_light;
            }}
            else
            {{
                light += {outside} - ambient_light;
            }}
        }}
        else
        {{
            light += {att} * {lit};
        }}
    }}
"""
    if lights == "array":
        body = "    for (int i = 0; i < 2; i++)\n" + shade("light_position[i]", "light_direction[i]",
                                                           "is_spot_light[i] == 1")
    else:
        body = shade("light_position", "light_direction", spot_test)
        if lights == "second":
            body += shade("light_position2", "light_direction", "false")
    text = f"""#version 330

// Input
in vec3 world_position;
in vec3 world_normal;

// Uniforms for light properties
{decls}
uniform vec3 eye_position;

uniform float material_kd;
uniform float material_ks;
uniform int material_shininess;

uniform vec3 object_color;

// Output
layout(location = 0) out vec4 out_color;

void main()
{{
    vec3 N = normalize(world_normal);
    vec3 V = normalize(eye_position - world_position);
    float ambient_light = {ambient};
    float light = ambient_light;
{body}{toon}{extra}    out_color = {out};
}}
"""
    return text.replace("\n", "\r\n") if crlf else text


# name -> (student() options, expected: "PASS" and a phrase of the interpretation, or "FAIL" and the cause's
# short name, or "FAIL" and None where only the term that differs may be named)
STUDENTS = {
    "s-int-1-degrees": (dict(), ("PASS", "attenuation 1/max(d^2, 1) (none in spot mode)")),
    "s-int-0-radians": (dict(switch="int-0", cutoff="radians"), ("PASS", "1/max(d^2, 1)")),
    "s-int-50-cosine": (dict(switch="int-50", cutoff="cosine"), ("PASS", "1/max(d^2, 1)")),
    "s-bool": (dict(switch="bool"), ("PASS", "1/max(d^2, 1)")),
    "s-float-flag": (dict(switch="float", point_att="d2-plus-1"), ("PASS", "Blinn")),
    "s-int-1-or-minus-1": (dict(switch="int-1-or-minus-1"), ("PASS", "Blinn")),
    "s-own-constants": (dict(point_att="own-constants"), ("PASS", "1/(1 + 0.2 d + 0.1 d^2) (yours)")),
    "s-no-attenuation": (dict(point_att="none"), ("PASS", "no attenuation")),
    "s-spot-attenuated": (dict(spot_att="max-d2-1"), ("PASS", "1/max(d^2, 1), ambient")),
    "s-ambient-0.3": (dict(ambient="0.3"), ("PASS", "ambient 0.3 object_color")),
    "s-phong": (dict(specular="phong"), ("PASS", "Phong")),
    "s-array": (dict(lights="array"), ("PASS", "Blinn")),
    "s-second-light": (dict(lights="second"), ("PASS", "Blinn")),
    "s-crlf": (dict(crlf=True), ("PASS", "Blinn")),
    "s-cut-off-hard-coded": (dict(cutoff="hard-coded"), ("FAIL", "cut-off hard-coded")),
    "s-radians-twice": (dict(cutoff="radians-twice"), ("FAIL", "radians twice")),
    "s-lighting-discarded": (dict(mistake="lighting-discarded"), ("FAIL", "lighting discarded")),
    "s-gate-on-v": (dict(mistake="gate-on-v"), ("FAIL", "no lum gate")),
    "s-reflect-sign": (dict(mistake="reflect-sign"), ("FAIL", "reflect sign")),
    "s-spot-added": (dict(mistake="spot-added"), ("FAIL", "spot factor added")),
    "s-no-ambient-outside": (dict(mistake="no-ambient-outside"), ("FAIL", "no ambient outside the cone")),
    "s-untinted": (dict(mistake="untinted"), ("FAIL", "light not tinted")),
    "s-falloff-cubed": (dict(mistake="falloff-cubed"), ("FAIL", "falloff exponent")),
    "s-shininess-hard-coded": (dict(mistake="shininess-hard-coded"), ("FAIL", "shininess hard-coded")),
    "s-specular-shadowed": (dict(mistake="specular-shadowed"), ("FAIL", "specular missing")),
    "s-toon": (dict(mistake="toon"), ("FAIL", "light quantized")),
    "s-extra-light": (dict(mistake="extra-light"), ("FAIL", "extra light")),
    "s-normal-w1": ("normal-w1", ("FAIL", "normal translated")),
    "s-outputs-not-written": ("outputs-not-written", ("FAIL", "output not written")),
}


def student_vertex(kind):
    if kind == "normal-w1":
        return edited(STUDENT_VERTEX, [("normalize(mat3(Model) * v_normal)", "vec3(Model * vec4(v_normal, 1.0))")],
                      kind)
    if kind == "outputs-not-written":
        return edited(STUDENT_VERTEX, [("    world_position = (Model * vec4(v_position, 1)).xyz;\n", ""),
                                       ("    world_normal = normalize(mat3(Model) * v_normal);\n", "")], kind)
    return STUDENT_VERTEX


def write_students(out, layout=None):
    """Each student's folder under OUT; with layout, the shaders inside that framework tree of the folder."""
    made = {}
    for name, (options, expect) in STUDENTS.items():
        folder = Path(out) / name
        shaders = folder / layout if layout else folder
        shaders.mkdir(parents=True, exist_ok=True)
        vertex = student_vertex(options) if isinstance(options, str) else STUDENT_VERTEX
        fragment = student() if isinstance(options, str) else student(**options)
        (shaders / "VertexShader.glsl").write_bytes(vertex.encode())
        (shaders / "FragmentShader.glsl").write_bytes(fragment.encode())
        made[name] = (folder, expect)
    return made
