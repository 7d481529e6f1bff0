#include "sim/report/svg_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace rtsim {

std::string escapeXml(const std::string& s) {
    std::string o;
    o.reserve(s.size());
    for (char c : s) {
        switch (c) {
        case '&': o += "&amp;"; break;
        case '<': o += "&lt;"; break;
        case '>': o += "&gt;"; break;
        case '"': o += "&quot;"; break;
        case '\'': o += "&#39;"; break;
        default: o += c;
        }
    }
    return o;
}

namespace {

/// Distinct line colours (Tableau 10).
const char* const kLineColours[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                    "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}

/// A short tick label: 1.5k, 2M, 0.25.
std::string tickLabel(double v) {
    char b[32];
    const double a = std::fabs(v);
    if (a >= 1e9) std::snprintf(b, sizeof b, "%gG", v / 1e9);
    else if (a >= 1e6) std::snprintf(b, sizeof b, "%gM", v / 1e6);
    else if (a >= 1e3) std::snprintf(b, sizeof b, "%gk", v / 1e3);
    else std::snprintf(b, sizeof b, "%g", v);
    return b;
}

/// About five round tick values covering [lo, hi].
std::vector<double> ticks(double lo, double hi) {
    const double span = hi - lo;
    if (!(span > 0)) return {lo};
    const double raw = span / 5.0;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    std::vector<double> t;
    for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) t.push_back(v);
    return t;
}

/// Viridis-like colour for f in [0, 1].
std::string colourAt(double f) {
    static const double stops[][3] = {{68, 1, 84},    {59, 82, 139}, {33, 145, 140},
                                      {94, 201, 98},  {253, 231, 37}};
    f = std::clamp(std::isfinite(f) ? f : 0.0, 0.0, 1.0);
    const double x = f * 4.0;
    const int i = std::min(3, int(x));
    const double t = x - i;
    char b[8];
    std::snprintf(b, sizeof b, "#%02x%02x%02x",
                  int(std::lround(stops[i][0] + t * (stops[i + 1][0] - stops[i][0]))),
                  int(std::lround(stops[i][1] + t * (stops[i + 1][1] - stops[i][1]))),
                  int(std::lround(stops[i][2] + t * (stops[i + 1][2] - stops[i][2]))));
    return b;
}

}  // namespace

std::string lineChartSvg(const LineChart& c) {
    for (const ChartSeries& s : c.series)
        if (s.y.size() != c.x.size())
            throw std::invalid_argument("chart '" + c.title + "': series '" + s.name + "' has " +
                                        std::to_string(s.y.size()) + " values for " +
                                        std::to_string(c.x.size()) + " x values");
    const double W = 640, H = 280, left = 64, right = 150, top = 28, bottom = 44;
    const double pw = W - left - right, ph = H - top - bottom;
    const double x0 = c.x.empty() ? 0.0 : c.x.front();
    const double x1 = c.x.empty() ? 1.0 : std::max(c.x.back(), x0 + 1e-9);
    double y1 = c.y_max;
    if (y1 <= c.y_min) {
        y1 = c.y_min + 1e-9;
        for (const ChartSeries& s : c.series)
            for (double v : s.y)
                if (std::isfinite(v)) y1 = std::max(y1, v);
    }
    const double y0 = c.y_min;
    auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
    auto py = [&](double y) { return top + ph - (y - y0) / (y1 - y0) * ph; };

    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"chart\" viewBox=\"0 0 " << W << " "
      << H << "\" role=\"img\" aria-label=\"" << escapeXml(c.title) << "\">\n";
    o << "<text x=\"" << left << "\" y=\"18\" class=\"title\">" << escapeXml(c.title)
      << "</text>\n";
    o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"#999\"/>\n";
    for (double t : ticks(y0, y1)) {
        o << "<line x1=\"" << left << "\" x2=\"" << left + pw << "\" y1=\"" << num(py(t))
          << "\" y2=\"" << num(py(t)) << "\" stroke=\"#e5e5e5\"/>";
        o << "<text x=\"" << left - 6 << "\" y=\"" << num(py(t) + 4)
          << "\" text-anchor=\"end\" class=\"tick\">" << tickLabel(t) << "</text>\n";
    }
    for (double t : ticks(x0, x1))
        o << "<text x=\"" << num(px(t)) << "\" y=\"" << top + ph + 16
          << "\" text-anchor=\"middle\" class=\"tick\">" << tickLabel(t) << "</text>\n";
    o << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 6
      << "\" text-anchor=\"middle\" class=\"label\">" << escapeXml(c.x_label) << "</text>\n";
    o << "<text transform=\"translate(14 " << top + ph / 2
      << ") rotate(-90)\" text-anchor=\"middle\" class=\"label\">" << escapeXml(c.y_label)
      << "</text>\n";
    for (size_t k = 0; k < c.series.size(); ++k) {
        const char* colour = kLineColours[k % (sizeof kLineColours / sizeof *kLineColours)];
        std::string d;
        bool pen = false;
        for (size_t i = 0; i < c.x.size(); ++i) {
            const double v = c.series[k].y[i];
            if (!std::isfinite(v)) {
                pen = false;
                continue;
            }
            d += (pen ? " L" : " M") + num(px(c.x[i])) + " " + num(py(std::clamp(v, y0, y1)));
            pen = true;
        }
        if (!d.empty())
            o << "<path d=\"" << d << "\" fill=\"none\" stroke=\"" << colour
              << "\" stroke-width=\"1.5\"/>\n";
        const double ly = top + 10 + 16 * double(k);
        o << "<line x1=\"" << left + pw + 10 << "\" x2=\"" << left + pw + 28 << "\" y1=\"" << ly
          << "\" y2=\"" << ly << "\" stroke=\"" << colour << "\" stroke-width=\"3\"/>";
        o << "<text x=\"" << left + pw + 32 << "\" y=\"" << ly + 4 << "\" class=\"tick\">"
          << escapeXml(c.series[k].name) << "</text>\n";
    }
    o << "</svg>\n";
    return o.str();
}

std::string heatMapSvg(const std::vector<double>& values, uint32_t columns, uint32_t rows,
                       const std::string& title, const std::string& unit, uint32_t max_cells) {
    if (values.size() != size_t(columns) * rows)
        throw std::invalid_argument("heat map '" + title + "': " + std::to_string(values.size()) +
                                    " values for " + std::to_string(columns) + " x " +
                                    std::to_string(rows) + " cells");
    uint32_t k = 1;
    while ((columns + k - 1) / k > max_cells || (rows + k - 1) / k > max_cells) ++k;
    const uint32_t bc = (columns + k - 1) / k, br = (rows + k - 1) / k;
    std::vector<double> block(size_t(bc) * br, 0.0);
    std::vector<uint32_t> count(block.size(), 0);
    for (uint32_t r = 0; r < rows; ++r)
        for (uint32_t col = 0; col < columns; ++col) {
            const size_t b = size_t(r / k) * bc + col / k;
            block[b] += values[size_t(r) * columns + col];
            ++count[b];
        }
    double lo = 0, hi = 0;
    bool first = true;
    for (size_t i = 0; i < block.size(); ++i) {
        block[i] /= std::max(1u, count[i]);
        if (first || block[i] < lo) lo = block[i];
        if (first || block[i] > hi) hi = block[i];
        first = false;
    }
    const double map_w = 480;
    const double cell = map_w / std::max(bc, 1u);
    const double map_h = cell * br, top = 28, left = 10;
    const double W = left + map_w + 110, H = top + map_h + 30;
    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"heatmap\" viewBox=\"0 0 " << W << " "
      << num(H) << "\" role=\"img\" aria-label=\"" << escapeXml(title) << "\">\n";
    o << "<text x=\"" << left << "\" y=\"18\" class=\"title\">" << escapeXml(title) << "</text>\n";
    o << "<g shape-rendering=\"crispEdges\">\n";
    for (uint32_t r = 0; r < br; ++r)
        for (uint32_t col = 0; col < bc; ++col) {
            const double v = block[size_t(r) * bc + col];
            o << "<rect x=\"" << num(left + col * cell) << "\" y=\"" << num(top + r * cell)
              << "\" width=\"" << num(cell + 0.05) << "\" height=\"" << num(cell + 0.05)
              << "\" fill=\"" << colourAt(hi > lo ? (v - lo) / (hi - lo) : 0.0) << "\"><title>"
              << tickLabel(v) << " " << escapeXml(unit) << "</title></rect>\n";
        }
    o << "</g>\n";
    // Colour scale: ten steps from the smallest (bottom) to the largest value (top).
    const double sx = left + map_w + 16, sh = std::max(60.0, map_h) / 10.0;
    for (int i = 0; i < 10; ++i)
        o << "<rect x=\"" << num(sx) << "\" y=\"" << num(top + (9 - i) * sh) << "\" width=\"16\" height=\""
          << num(sh + 0.05) << "\" fill=\"" << colourAt((i + 0.5) / 10.0) << "\"/>";
    o << "\n<text x=\"" << num(sx + 20) << "\" y=\"" << num(top + 10) << "\" class=\"tick\">"
      << tickLabel(hi) << "</text>";
    o << "<text x=\"" << num(sx + 20) << "\" y=\"" << num(top + 10 * sh) << "\" class=\"tick\">"
      << tickLabel(lo) << "</text>";
    o << "<text x=\"" << num(sx) << "\" y=\"" << num(top + 10 * sh + 16) << "\" class=\"tick\">"
      << escapeXml(unit) << "</text>\n";
    if (k > 1)
        o << "<text x=\"" << left << "\" y=\"" << num(top + map_h + 18) << "\" class=\"tick\">"
          << "each cell: the mean of " << k << " x " << k << " tiles</text>\n";
    o << "</svg>\n";
    return o.str();
}

}  // namespace rtsim
