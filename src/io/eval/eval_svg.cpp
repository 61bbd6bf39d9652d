#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "keyrig/io/eval_report_io.hpp"
#include "keyrig/io/file.hpp"

namespace keyrig::io {

namespace {

constexpr double kWidth = 960, kHeight = 540, kLeft = 80, kRight = 24, kTop = 44, kGap = 56,
                 kBottom = 48;

std::string fmt(double v, int decimals = 1) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

// A "nice" tick step (1, 2 or 5 × 10^k) giving about `n` ticks over [0, hi].
double tick_step(double hi, int n) {
  const double raw = hi / n;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

// Upper end of the value axis: the 99th percentile (so that a single spike does not flatten the
// rest; larger values are drawn at the top edge), at least a small positive number.
double axis_top(const std::vector<const std::vector<double>*>& series) {
  std::vector<double> v;
  for (const auto* s : series)
    for (double x : *s)
      if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) return 1.0;
  std::sort(v.begin(), v.end());
  const double hi = v[static_cast<size_t>(0.99 * static_cast<double>(v.size() - 1))];
  return std::max(hi * 1.1, 1e-6);
}

struct Line {
  const std::vector<double>* values;
  std::string colour, label;
};

void panel(std::string& svg, double y0, double h, const std::vector<double>& t,
           const std::vector<Line>& lines, const std::string& title, const std::string& unit,
           int decimals) {
  const double x0 = kLeft, w = kWidth - kLeft - kRight;
  const double t0 = t.empty() ? 0.0 : t.front(),
               t1 = t.empty() ? 1.0 : std::max(t.back(), t0 + 1e-9);
  std::vector<const std::vector<double>*> all;
  for (const auto& l : lines) all.push_back(l.values);
  const double top = axis_top(all);
  const double step = tick_step(top, 5);
  auto X = [&](double tt) { return x0 + (tt - t0) / (t1 - t0) * w; };
  auto Y = [&](double v) { return y0 + h - std::min(v, top) / top * h; };
  svg += "<text x='" + fmt(x0) + "' y='" + fmt(y0 - 10) + "' font-size='15' font-weight='bold'>" +
         escape(title) + "</text>\n";
  svg += "<rect x='" + fmt(x0) + "' y='" + fmt(y0) + "' width='" + fmt(w) + "' height='" + fmt(h) +
         "' fill='#fbfbfb' stroke='#444'/>\n";
  for (double v = 0; v <= top + 1e-12; v += step) {
    svg += "<line x1='" + fmt(x0) + "' x2='" + fmt(x0 + w) + "' y1='" + fmt(Y(v)) + "' y2='" +
           fmt(Y(v)) + "' stroke='#ddd'/>\n";
    svg += "<text x='" + fmt(x0 - 6) + "' y='" + fmt(Y(v) + 4) +
           "' font-size='11' text-anchor='end'>" +
           fmt(v, step < 1 ? (step < 0.1 ? 3 : 2) : decimals) + "</text>\n";
  }
  const double tstep = tick_step(t1 - t0, 10);
  for (double tt = std::ceil(t0 / tstep) * tstep; tt <= t1 + 1e-9; tt += tstep) {
    svg += "<line x1='" + fmt(X(tt)) + "' x2='" + fmt(X(tt)) + "' y1='" + fmt(y0 + h) + "' y2='" +
           fmt(y0 + h + 4) + "' stroke='#444'/>\n";
    svg += "<text x='" + fmt(X(tt)) + "' y='" + fmt(y0 + h + 16) +
           "' font-size='11' text-anchor='middle'>" + fmt(tt, tstep < 1 ? 1 : 0) + "</text>\n";
  }
  svg += "<text transform='translate(" + fmt(20) + "," + fmt(y0 + h / 2) +
         ") rotate(-90)' font-size='12' text-anchor='middle'>" + escape(unit) + "</text>\n";
  double lx = x0 + w - 10;
  for (auto l = lines.rbegin(); l != lines.rend(); ++l) {
    // Gaps (NaN) split a line into several polylines.
    std::string pts;
    auto flush = [&] {
      if (!pts.empty())
        svg += "<polyline fill='none' stroke='" + l->colour + "' stroke-width='1.2' points='" +
               pts + "'/>\n";
      pts.clear();
    };
    for (size_t i = 0; i < t.size() && i < l->values->size(); ++i) {
      const double v = (*l->values)[i];
      if (!std::isfinite(v)) {
        flush();
        continue;
      }
      pts += fmt(X(t[i])) + "," + fmt(Y(v)) + " ";
    }
    flush();
    const double tw = 7.0 * static_cast<double>(l->label.size()) + 24;
    lx -= tw;
    svg += "<line x1='" + fmt(lx) + "' x2='" + fmt(lx + 16) + "' y1='" + fmt(y0 + 14) + "' y2='" +
           fmt(y0 + 14) + "' stroke='" + l->colour + "' stroke-width='3'/>\n";
    svg += "<text x='" + fmt(lx + 20) + "' y='" + fmt(y0 + 18) + "' font-size='12'>" +
           escape(l->label) + "</text>\n";
  }
}

}  // namespace

std::string format_eval_svg(const eval::EvaluationReport& r) {
  std::string svg =
      "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" +
      fmt(kWidth, 0) + "' height='" + fmt(kHeight, 0) + "' viewBox='0 0 " + fmt(kWidth, 0) + " " +
      fmt(kHeight, 0) +
      "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  const double h = (kHeight - kTop - kGap - kBottom) / 2;
  std::vector<double> t;
  const double t0 = r.times_s.empty() ? 0.0 : r.times_s.front();
  for (double x : r.times_s) t.push_back(x - t0);
  panel(svg, kTop, h, t,
        {{&r.frame_direction_mean_deg, "#1f77b4", "mean over references"},
         {&r.frame_direction_max_deg, "#ff7f0e", "max"}},
        "Direction error per frame: " + r.animated + " vs " + r.keypoints, "degrees", 0);
  panel(svg, kTop + h + kGap, h, t,
        {{&r.frame_input_jitter_mps2, "#2ca02c", "input (keypoints)"},
         {&r.frame_output_jitter_mps2, "#d62728", "output (rig joints)"}},
        "Jitter (acceleration) per frame", "m/s²", 0);
  svg += "<text x='" + fmt(kWidth / 2) + "' y='" + fmt(kHeight - 10) +
         "' font-size='12' text-anchor='middle'>time (s)</text>\n</svg>\n";
  return svg;
}

Status write_eval_svg(const std::string& path, const eval::EvaluationReport& report) {
  return write_file_atomic(path, format_eval_svg(report));
}

}  // namespace keyrig::io
