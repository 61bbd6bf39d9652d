// keyrig/io/eval_report_io.hpp — `keyrig eval`'s report as JSON (for scripts) and as an SVG chart
// (direction error and jitter over time, for people).
// Units as in eval/evaluation_report.hpp: degrees, rig metres (JSON keys end in _deg, _m, _mps2),
// seconds. NaN (not measurable) is written as JSON null and leaves a gap in the chart's lines.
#pragma once

#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/eval/evaluation_report.hpp"

namespace keyrig::io {

// JSON document: {"format": "keyrig.eval", "version": 1, "inputs", "summary", "references",
// "positions", "motion", "feet", "held", "frames": {"time_s", "direction_mean_deg", ...}}
// (docs/eval.md lists every field).
std::string format_eval_json(const eval::EvaluationReport& report);

// An SVG picture (960 × 540): top panel direction error per frame (mean and max over the
// references, degrees), bottom panel jitter per frame (input and output, m/s²), both against time
// in seconds, with axes, ticks, labels and a legend.
std::string format_eval_svg(const eval::EvaluationReport& report);

// Atomic writes (io::write_file_atomic). Errors: Io naming `path`.
Status write_eval_json(const std::string& path, const eval::EvaluationReport& report);
Status write_eval_svg(const std::string& path, const eval::EvaluationReport& report);

}  // namespace keyrig::io
