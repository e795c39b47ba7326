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
