#include "lab/lab_infer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

namespace pl {
namespace {

// A token of GLSL as far as the reading needs it: names, numbers and operators. One pass, linear in the
// text, no recursion: the text is the student's.
struct Token {
    enum Kind { Name, Number, Operator } kind;
    std::string text;
};

std::vector<Token> tokenize(const std::string& s) {
    std::vector<Token> out;
    size_t i = 0;
    auto isName = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    while (i < s.size()) {
        const char c = s[i];
        if (std::isspace(static_cast<unsigned char>(c))) {
            ++i;
        } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
            size_t j = i;
            while (j < s.size() && isName(s[j]))
                ++j;
            out.push_back({Token::Name, s.substr(i, j - i)});
            i = j;
        } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                   (c == '.' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
            size_t j = i;
            while (j < s.size() && (isName(s[j]) || s[j] == '.' ||
                                    ((s[j] == '+' || s[j] == '-') && (s[j - 1] == 'e' || s[j - 1] == 'E'))))
                ++j;
            out.push_back({Token::Number, s.substr(i, j - i)});
            i = j;
        } else {
            static const char* pairs[] = {"==", "!=", "<=", ">=", "&&", "||"};
            std::string op(1, c);
            for (const char* p : pairs)
                if (s.compare(i, 2, p) == 0) op = p;
            out.push_back({Token::Operator, op});
            i += op.size();
        }
    }
    return out;
}

std::optional<double> literal(const std::vector<Token>& t, size_t i, bool negative = false) {
    if (i >= t.size()) return std::nullopt;
    if (t[i].kind == Token::Name && (t[i].text == "true" || t[i].text == "false"))
        return t[i].text == "true" ? 1.0 : 0.0;
    if (t[i].kind != Token::Number) return std::nullopt;
    std::string digits = t[i].text;
    while (!digits.empty() &&
           (digits.back() == 'f' || digits.back() == 'F' || digits.back() == 'u' || digits.back() == 'U'))
        digits.pop_back();
    char* end = nullptr;
    const double v = std::strtod(digits.c_str(), &end);
    if (end == digits.c_str() || *end || !std::isfinite(v)) return std::nullopt;
    return negative ? -v : v;
}

bool isComparison(const std::string& op) {
    return op == "==" || op == "!=" || op == "<" || op == ">" || op == "<=" || op == ">=";
}

// What the text does with one name.
struct Uses {
    bool radians = false, cos = false;   // radians(NAME), cos(NAME)
    bool comparedWithExpression = false; // NAME against something that is no constant
    bool condition = false;              // if (NAME), !NAME, NAME ? ..., NAME && ...
    std::vector<std::pair<std::string, double>>
        comparedWith; // (operator as if NAME is on its left, constant)
};

std::string mirrored(const std::string& op) {
    return op == "<" ? ">" : op == ">" ? "<" : op == "<=" ? ">=" : op == ">=" ? "<=" : op;
}

Uses usesOf(const std::vector<Token>& t, const std::string& name) {
    Uses u;
    for (size_t i = 0; i < t.size(); ++i) {
        if (t[i].kind != Token::Name || t[i].text != name) continue;
        // NAME[...]: an array's element stands for the array.
        size_t after = i + 1;
        if (after < t.size() && t[after].text == "[") {
            int depth = 0;
            while (after < t.size()) {
                if (t[after].text == "[") ++depth;
                if (t[after].text == "]" && --depth == 0) break;
                ++after;
            }
            ++after;
        }
        const std::string before = i ? t[i - 1].text : "", before2 = i > 1 ? t[i - 2].text : "";
        const std::string next = after < t.size() ? t[after].text : "";
        if (before == "(" && (before2 == "radians")) u.radians = true;
        if (before == "(" && (before2 == "cos")) u.cos = true;
        if (isComparison(next)) {
            const bool negative = after + 1 < t.size() && t[after + 1].text == "-";
            if (std::optional<double> v = literal(t, after + 1 + (negative ? 1 : 0), negative))
                u.comparedWith.push_back({next, *v});
            else
                u.comparedWithExpression = true;
        }
        if (isComparison(before)) {
            const bool negative =
                i >= 3 && t[i - 3].text == "-" && (i < 4 || t[i - 4].kind == Token::Operator);
            if (std::optional<double> v = literal(t, i - 2, false))
                u.comparedWith.push_back({mirrored(before), negative ? -*v : *v});
            else
                u.comparedWithExpression = true;
        }
        if ((before == "(" && before2 == "if" && next == ")") || before == "!" || next == "?" ||
            next == "&&" || next == "||" || before == "&&" || before == "||")
            u.condition = true;
    }
    return u;
}

// The locals a name is copied into whole (`float limit = NAME;`): what the text does with them, it does with
// the name. One level: a copy of a copy is not followed.
std::vector<std::string> copiesOf(const std::vector<Token>& t, const std::string& name) {
    std::vector<std::string> out;
    for (size_t i = 2; i + 1 < t.size(); ++i)
        if (t[i].text == name && t[i - 1].text == "=" && t[i + 1].text == ";" && t[i - 2].kind == Token::Name)
            out.push_back(t[i - 2].text);
    return out;
}

Uses mergedUses(const std::vector<Token>& t, const std::string& name) {
    Uses u = usesOf(t, name);
    for (const std::string& copy : copiesOf(t, name)) {
        const Uses c = usesOf(t, copy);
        u.radians = u.radians || c.radians;
        u.cos = u.cos || c.cos;
        u.comparedWithExpression = u.comparedWithExpression || c.comparedWithExpression;
        u.condition = u.condition || c.condition;
        u.comparedWith.insert(u.comparedWith.end(), c.comparedWith.begin(), c.comparedWith.end());
    }
    return u;
}

std::string numberText(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

// The switch's (on, off) pairs a constant comparison allows: the constant on one side, a value on the other.
std::vector<std::pair<double, double>> switchValues(const Uses& u) {
    std::vector<std::pair<double, double>> out;
    auto add = [&](double a, double b) {
        if (a == b) return;
        if (std::find(out.begin(), out.end(), std::pair{a, b}) == out.end()) out.push_back({a, b});
        if (std::find(out.begin(), out.end(), std::pair{b, a}) == out.end()) out.push_back({b, a});
    };
    for (const auto& [op, c] : u.comparedWith) {
        if (op == "==" || op == "!=") {
            add(c, c == 0 ? 1.0 : 0.0);
        } else if (op == ">" || op == "<=") {
            add(std::floor(c) + 1, std::floor(c));
        } else {
            add(std::ceil(c), std::ceil(c) - 1);
        }
    }
    if (u.condition || out.empty()) add(1.0, 0.0);
    return out;
}

bool contains(const std::string& name, const char* part) {
    std::string lower = name;
    for (char& c : lower)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return lower.find(part) != std::string::npos;
}

enum class Scalarish { Float, Integer, Bool, Vec3, Other };
Scalarish shapeOf(int glType) {
    const std::string t = glTypeName(glType);
    if (t == "float") return Scalarish::Float;
    if (t == "int" || t == "uint") return Scalarish::Integer;
    if (t == "bool") return Scalarish::Bool;
    if (t == "vec3" || t == "vec4") return Scalarish::Vec3;
    return Scalarish::Other;
}

std::string lightName(int light) {
    return light == 0   ? "the light's"
           : light == 1 ? "the second light's"
                        : "light " + std::to_string(light + 1) + "'s";
}

} // namespace

std::string withoutComments(const std::string& s) {
    std::string out = s;
    for (size_t i = 0; i + 1 < out.size(); ++i) {
        if (out[i] == '/' && out[i + 1] == '/') {
            while (i < out.size() && out[i] != '\n')
                out[i++] = ' ';
        } else if (out[i] == '/' && out[i + 1] == '*') {
            out[i] = out[i + 1] = ' ';
            i += 2;
            while (i < out.size() && !(out[i] == '*' && i + 1 < out.size() && out[i + 1] == '/')) {
                if (out[i] != '\n') out[i] = ' ';
                ++i;
            }
            if (i + 1 < out.size()) out[i] = out[i + 1] = ' ';
        }
    }
    return out;
}

LabBindings withTextInference(const LabProgram& program, LabBindings bindings,
                              std::vector<std::string>* inferred) {
    for (const LabUniformGuess& g : guessLabUniforms(program, bindings)) {
        if (g.candidates.empty()) continue;
        bindings[g.uniform] = g.candidates.front().binding;
        if (inferred) inferred->push_back("`" + g.uniform + "` = " + g.candidates.front().meaning);
    }
    return bindings;
}

std::vector<std::string> unwrittenVaryings(const LabProgram& program) {
    const std::vector<Token> vs = tokenize(withoutComments(program.vertexSource));
    const std::vector<Token> fs = tokenize(withoutComments(program.fragmentSource));
    std::vector<std::string> out;
    for (size_t i = 0; i + 2 < vs.size(); ++i) {
        if (vs[i].text != "out" || vs[i + 1].kind != Token::Name || vs[i + 2].kind != Token::Name) continue;
        const std::string& name = vs[i + 2].text;
        bool written = false, read = false;
        for (size_t j = 0; j < vs.size() && !written; ++j) {
            if (vs[j].text != name || j == i + 2) continue;
            size_t k = j + 1;
            // NAME.xyz, NAME[i]: a part of it written is it written.
            if (k + 1 < vs.size() && vs[k].text == ".") k += 2;
            if (k < vs.size() && vs[k].text == "[")
                while (k < vs.size() && vs[k].text != "]")
                    ++k;
            if (k < vs.size() && vs[k].text == "]") ++k;
            if (k < vs.size() && vs[k].text == "=") written = true;
            if (k + 1 < vs.size() && vs[k].kind == Token::Operator && vs[k + 1].text == "=" &&
                vs[k].text.size() == 1 && std::string("+-*/").find(vs[k].text) != std::string::npos)
                written = true;
            if (j > 0 && (vs[j - 1].text == "out" || vs[j - 1].text == "inout")) written = true; // f(out x)
        }
        for (size_t j = 1; j < fs.size() && !read; ++j)
            read = fs[j].text == name && fs[j - 1].text != "in";
        if (!written && read) out.push_back(name);
    }
    return out;
}

std::vector<LabUniformGuess> guessLabUniforms(const LabProgram& program, const LabBindings& bindings) {
    const std::vector<Token> tokens =
        tokenize(withoutComments(program.vertexSource) + "\n" + withoutComments(program.fragmentSource));
    // The lights the bound uniforms already describe: a name of the student's own for a position is the lab's
    // light where nothing fills light_position, else the next light.
    std::set<std::pair<LabQuantity, int>> filled;
    for (const LabUniform& u : program.uniforms)
        if (std::optional<LabBinding> b = labBindingOf(u, bindings))
            for (uint32_t e = 0; e < u.arraySize; ++e)
                filled.insert({b->quantity, b->light + int(e)});
    auto nextLight = [&](LabQuantity q) {
        int light = 0;
        while (filled.count({q, light}))
            ++light;
        return light;
    };
    std::vector<LabUniformGuess> out;
    for (const LabUniform& u : program.uniforms) {
        if (labBindingOf(u, bindings)) continue;
        LabUniformGuess g;
        g.uniform = u.name;
        const Uses uses = mergedUses(tokens, u.name);
        const Scalarish shape = shapeOf(u.glType);
        auto candidate = [&](LabQuantity q, const std::string& meaning, int light = 0) {
            LabBinding b(q, light);
            g.candidates.push_back({b, meaning});
        };
        const bool isArray = u.arraySize > 1;
        const std::string whose = isArray ? "each light's" : "the light's";
        if (shape == Scalarish::Float || shape == Scalarish::Integer || shape == Scalarish::Bool) {
            const bool cutoffUse =
                uses.radians || uses.cos || (uses.comparedWithExpression && !uses.condition);
            const bool switchUse = !uses.comparedWith.empty() || uses.condition || shape == Scalarish::Bool;
            std::vector<std::pair<LabQuantity, std::string>> cutoffs;
            if (shape == Scalarish::Float || (shape == Scalarish::Integer && uses.radians)) {
                const std::pair<LabQuantity, std::string> deg{LabQuantity::CutoffDeg, "cut-off in degrees"},
                    rad{LabQuantity::CutoffRad, "cut-off in radians"},
                    cosine{LabQuantity::CosCutoff, "cosine of the cut-off"};
                // What the text shows is kept: a mistake elsewhere in the shader must not make another unit
                // look nearer. Only a cut-off the text says nothing of is tried in each.
                cutoffs = uses.radians                  ? std::vector{deg}
                          : uses.cos                    ? std::vector{rad}
                          : uses.comparedWithExpression ? std::vector{cosine}
                                                        : std::vector{cosine, deg, rad};
            }
            auto addCutoffs = [&] {
                for (const auto& [q, meaning] : cutoffs)
                    candidate(q, (isArray ? "each light's " : "") + meaning);
            };
            auto addSwitches = [&] {
                for (const auto& [on, off] : switchValues(uses)) {
                    LabBinding b(LabQuantity::Spot);
                    b.on = on;
                    b.off = off;
                    g.candidates.push_back({b, std::string(isArray ? "each light's " : "") + "spot switch, " +
                                                   numberText(on) + " when on (" + numberText(off) +
                                                   " when off)"});
                }
            };
            if (cutoffUse || (!switchUse && (contains(u.name, "cut") || contains(u.name, "angle")))) {
                addCutoffs();
                if (switchUse) addSwitches();
            } else if (switchUse || contains(u.name, "spot") || contains(u.name, "type") ||
                       contains(u.name, "mode")) {
                addSwitches();
                addCutoffs();
            } else {
                g.tried =
                    "not compared with a constant (a spot switch), nor given to radians() or cos(), nor "
                    "compared with a dot product (a cut-off)";
            }
        } else if (shape == Scalarish::Vec3) {
            const bool light =
                contains(u.name, "light") || contains(u.name, "lamp") || contains(u.name, "spot");
            if (light && contains(u.name, "pos")) {
                const int l = nextLight(LabQuantity::LightPosition);
                candidate(LabQuantity::LightPosition,
                          isArray ? "each light's position" : lightName(l) + " position", l);
            } else if (contains(u.name, "dir")) {
                const int l = nextLight(LabQuantity::LightDirection);
                candidate(LabQuantity::LightDirection,
                          isArray ? "each spot's direction" : lightName(l) + " spot direction", l);
            } else if ((contains(u.name, "eye") || contains(u.name, "cam") || contains(u.name, "view")) &&
                       contains(u.name, "pos")) {
                candidate(LabQuantity::EyePosition, "the camera's position");
            } else if (light && (contains(u.name, "col") || contains(u.name, "intens"))) {
                const int l = nextLight(LabQuantity::LightColor);
                candidate(LabQuantity::LightColor, isArray ? "each light's color" : lightName(l) + " color",
                          l);
            } else if (contains(u.name, "att")) {
                candidate(LabQuantity::Attenuation, whose + " attenuation (kc, kl, kq)");
            } else {
                g.tried = "a vec3 whose name says neither a light's position, direction or color, the eye's "
                          "position nor an attenuation";
            }
        } else {
            g.tried = std::string("a ") + glTypeName(u.glType) + ", which no quantity of the lab's is";
        }
        if (!g.candidates.empty())
            for (uint32_t e = 0; e < u.arraySize; ++e)
                filled.insert(
                    {g.candidates.front().binding.quantity, g.candidates.front().binding.light + int(e)});
        out.push_back(std::move(g));
    }
    return out;
}

} // namespace pl
