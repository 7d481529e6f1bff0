// The HTML report of a run directory (rtsim report DIR): one self-contained page, with the
// chip's image, the golden image and their difference map embedded as data: URIs, the summary
// tables (from stats.json), time-series plots (unit utilisation, DRAM bandwidth, packets in
// flight, cache hit rates) and a heat map of cycles per tile as inline SVG, and a small inline
// script that marks the page rendered (body data-rendered="ok") once every image has decoded,
// or names the failure (body data-error) — no network, no external file.
#pragma once

#include <string>

namespace rtsim {

/// The page for the run in DIR (written by rtsim run or rtsim replay). Throws
/// std::invalid_argument naming DIR if it is not a directory or holds no readable stats.json,
/// or the file naming what is malformed; images listed in stats.json "files" but missing are
/// errors too.
/// A sequence's folder (`rtsim run --frames N --out DIR`: sequence.json, no stats.json) gets
/// the sequence's page instead: per-frame cycles, fps and DRAM traffic as charts and a table,
/// the totals, and the first and last frames' chip images.
std::string runReportHtml(const std::string& dir);

}  // namespace rtsim
