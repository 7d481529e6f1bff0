// Charts as inline SVG text for the HTML report (rtsim report): line charts of time series
// and a heat map over a grid, with axes, ticks and a legend, no script and no external file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rtsim {

/// Text safe inside XML/HTML content and attribute values (& < > " ').
std::string escapeXml(const std::string& s);

/// One line of a chart: y per x of the chart (NaN: no value, the line breaks there).
struct ChartSeries {
    std::string name;
    std::vector<double> y;
};

/// A line chart of several series over one x axis.
struct LineChart {
    std::string title;
    std::string x_label;
    std::string y_label;
    std::vector<double> x;  ///< increasing
    std::vector<ChartSeries> series;
    double y_min = 0.0;     ///< lower end of the y axis
    double y_max = -1.0;    ///< upper end; below y_min: the largest value (at least y_min + 1e-9)
};

/// The chart as an <svg> element (640 x 280 user units, scaled to the page width). Throws
/// std::invalid_argument if a series' length differs from x's.
std::string lineChartSvg(const LineChart& chart);

/// A heat map of columns x rows cells (values[row * columns + column], row 0 at the top),
/// coloured from the smallest to the largest value, with a colour scale labelled in `unit`.
/// Grids wider or taller than max_cells are shown as blocks of k x k cells (their mean), k
/// the smallest that fits; the caption says so. Throws std::invalid_argument if values does
/// not hold columns x rows entries.
std::string heatMapSvg(const std::vector<double>& values, uint32_t columns, uint32_t rows,
                       const std::string& title, const std::string& unit,
                       uint32_t max_cells = 128);

}  // namespace rtsim
