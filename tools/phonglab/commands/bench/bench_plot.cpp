// The bench's Pareto plot (docs/bench.md): error against GPU time, one panel per scene, as SVG.
#include "commands/bench/bench_plot.h"

#include "core/untrusted_text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>

namespace pl {
namespace {

using nlohmann::json;

// Text for the SVG: controls and bytes that are no UTF-8 escaped (XML allows neither), then XML's markup.
std::string escape(const std::string& text) {
    std::string out;
    for (char ch : printable(text))
        out += ch == '<' ? "&lt;" : ch == '>' ? "&gt;" : ch == '&' ? "&amp;" : std::string(1, ch);
    return out;
}

struct PlotPoint {
    double t, e;
    std::string label;
    bool front = false;
};

// The points' labels: points within a few pixels of each other merge into one label, the front's placed
// first, and a label that would overlap another (or leave the panel) is left out.
void drawLabels(std::ostringstream& svg, const std::vector<PlotPoint>& pts,
                const std::function<double(double)>& X, const std::function<double(double)>& Y, double left,
                double right, double top, double bottom) {
    struct Label {
        double x, y;
        std::string text;
        bool front;
    };
    std::vector<Label> labels;
    for (const PlotPoint& p : pts) {
        auto near = std::find_if(labels.begin(), labels.end(), [&](const Label& l) {
            return std::abs(l.x - X(p.t)) < 8 && std::abs(l.y - Y(p.e)) < 6;
        });
        if (near == labels.end()) {
            labels.push_back({X(p.t), Y(p.e), p.label, p.front});
        } else {
            const bool full = near->text.size() >= 48;
            if (!full)
                near->text += ", " + p.label;
            else if (near->text.back() != '.')
                near->text += ", ...";
            near->front = near->front || p.front;
        }
    }
    std::stable_sort(labels.begin(), labels.end(),
                     [](const Label& a, const Label& b) { return a.front && !b.front; });
    struct Box {
        double x0, y0, x1, y1;
    };
    std::vector<Box> taken;
    for (const Label& l : labels)
        taken.push_back({l.x - 5, l.y - 5, l.x + 5, l.y + 5});
    for (const Label& l : labels) {
        const double w = 6.2 * double(l.text.size()), h = 12;
        // Right of the point above or below it, then left of it.
        const double dx[] = {7, 7, -7 - w, -7 - w}, dy[] = {-3, 11, -3, 11};
        for (int k = 0; k < 4; ++k) {
            Box b{l.x + dx[k], l.y + dy[k] - h + 2, l.x + dx[k] + w, l.y + dy[k] + 2};
            if (b.x0 < left || b.x1 > right || b.y0 < top || b.y1 > bottom) continue;
            if (std::any_of(taken.begin(), taken.end(), [&](const Box& o) {
                    return b.x0 < o.x1 && o.x0 < b.x1 && b.y0 < o.y1 && o.y0 < b.y1;
                }))
                continue;
            taken.push_back(b);
            svg << "<text x='" << b.x0 << "' y='" << l.y + dy[k] << "' fill='#333'>" << escape(l.text)
                << "</text>\n";
            break;
        }
    }
}

} // namespace

// Error against time, one panel per scene (cases of different scenes are not alternatives to each other),
// both axes logarithmic: times span three decades once float16 and 4x MSAA are in, errors eight. The Pareto
// front (no other case of the scene both faster and more accurate) is filled and joined. Cases within a few
// pixels of each other share one label (smooth, fragment, specialized and float32 are one frame; others land
// close by chance); a label that would overlap another is left out, front labels first, and report.md has
// every number.
std::string paretoSvg(const json& cases, const std::string& device) {
    std::vector<std::string> scenes;
    for (const json& c : cases)
        if (std::find(scenes.begin(), scenes.end(), c["scene"].get<std::string>()) == scenes.end())
            scenes.push_back(c["scene"]);
    const double W = 1000, PH = 330, L = 80, R = 30, T = 72, B = 50, gap = 34;
    const double H = T + double(std::max<size_t>(scenes.size(), 1)) * (PH + gap) - gap + B;
    double t0 = 1e30, t1 = -1e30, e0 = 1e30, e1 = -1e30; // shared axes: the panels compare at a glance
    for (const json& c : cases) {
        double t = std::max(c["gpu_ms"]["median"].get<double>(), 1e-3);
        double e = std::max(c["error"]["mean_abs"].get<double>(), 1e-9);
        t0 = std::min(t0, std::log10(t)), t1 = std::max(t1, std::log10(t));
        e0 = std::min(e0, std::log10(e)), e1 = std::max(e1, std::log10(e));
    }
    if (cases.empty()) t0 = 0, t1 = 1, e0 = -3, e1 = 0;
    // Time bounds on the 1-2-5 ticks around the data, error bounds on whole decades.
    auto tick = [](double logT, bool up) {
        double decade = std::floor(logT), best = up ? decade + 1 : decade;
        for (double m : {1.0, 2.0, 5.0, 10.0}) {
            double v = decade + std::log10(m);
            if (up ? (v >= logT - 1e-9 && v < best) : (v <= logT + 1e-9 && v > best)) best = v;
        }
        return best;
    };
    t0 = tick(t0, false), t1 = tick(t1, true), e0 = std::floor(e0), e1 = std::ceil(e1);
    if (t1 - t0 < 0.3) t1 = t0 + 0.3;
    if (e1 - e0 < 1) e1 = e0 + 1;
    auto X = [&](double t) { return L + (std::log10(t) - t0) / (t1 - t0) * (W - L - R); };
    std::ostringstream svg;
    svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
        << "' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n";
    svg << "<text x='" << W / 2 << "' y='20' text-anchor='middle' font-size='14'>What accuracy costs: error "
        << "against GPU time per frame (" << escape(device) << ")</text>\n";
    svg << "<text x='" << W / 2
        << "' y='38' text-anchor='middle' fill='#555'>one panel per scene; filled and joined: the Pareto "
           "front "
        << "(no case both faster and more accurate); one label for nearby cases</text>\n";
    svg << "<text x='" << (L + W - R) / 2 << "' y='" << H - 12
        << "' text-anchor='middle'>GPU time per frame, ms (median, log scale)</text>\n";
    svg << "<text transform='translate(16," << (T + H - B) / 2 << ") rotate(-90)' text-anchor='middle'>mean "
        << "absolute error against the reference (log scale)</text>\n";
    const char* palette[] = {"#c33", "#36c", "#393", "#c83", "#839"};
    for (size_t si = 0; si < scenes.size(); ++si) {
        const char* color = palette[si % 5];
        const double top = T + double(si) * (PH + gap), bottom = top + PH;
        auto Y = [&](double e) { return top + (e1 - std::log10(e)) / (e1 - e0) * PH; };
        svg << "<rect x='" << L << "' y='" << top << "' width='" << W - L - R << "' height='" << PH
            << "' fill='none' stroke='black'/>\n<text x='" << L << "' y='" << top - 7 << "' fill='" << color
            << "' font-size='13'>" << escape(scenes[si]) << "</text>\n";
        for (int e = int(e0); e <= int(e1); ++e)
            svg << "<line x1='" << L << "' y1='" << Y(std::pow(10.0, e)) << "' x2='" << W - R << "' y2='"
                << Y(std::pow(10.0, e)) << "' stroke='#e4e4e4'/>\n<text x='" << L - 6 << "' y='"
                << Y(std::pow(10.0, e)) + 4 << "' text-anchor='end'>1e" << e << "</text>\n";
        for (int d = int(std::floor(t0)); d <= int(std::floor(t1)); ++d)
            for (double m : {1.0, 2.0, 5.0}) {
                double t = m * std::pow(10.0, d);
                if (std::log10(t) < t0 - 1e-9 || std::log10(t) > t1 + 1e-9) continue;
                svg << "<line x1='" << X(t) << "' y1='" << top << "' x2='" << X(t) << "' y2='" << bottom
                    << "' stroke='#e4e4e4'/>\n";
                if (si + 1 == scenes.size())
                    svg << "<text x='" << X(t) << "' y='" << bottom + 16 << "' text-anchor='middle'>" << t
                        << "</text>\n";
            }

        std::vector<PlotPoint> pts;
        for (const json& c : cases)
            if (c["scene"] == scenes[si]) {
                std::string variant = c["variant"];
                if (c["axis"] == "msaa") variant += " MSAA";
                pts.push_back({std::max(c["gpu_ms"]["median"].get<double>(), 1e-3),
                               std::max(c["error"]["mean_abs"].get<double>(), 1e-9), variant});
            }
        std::sort(pts.begin(), pts.end(), [](const PlotPoint& a, const PlotPoint& b) {
            return a.t < b.t || (a.t == b.t && a.e < b.e);
        });
        double best = 1e30;
        svg << "<polyline fill='none' stroke='" << color << "' stroke-width='2' points='";
        for (PlotPoint& p : pts)
            if (p.e < best) {
                p.front = true, best = p.e;
                svg << X(p.t) << "," << Y(p.e) << " ";
            }
        svg << "'/>\n";
        for (const PlotPoint& p : pts)
            svg << "<circle cx='" << X(p.t) << "' cy='" << Y(p.e) << "' r='" << (p.front ? 5 : 3.5)
                << "' fill='" << (p.front ? color : "white") << "' stroke='" << color << "'/>\n";

        drawLabels(svg, pts, X, Y, L, W - R, top, bottom);
    }
    svg << "</svg>\n";
    return svg.str();
}

} // namespace pl
