// OpenSim / OpenCap marker trajectories (.trc). docs/formats.md, "TRC marker files".
// Tab-separated text: a PathFileType line, a line of header keys and one of their values
// (DataRate, CameraRate, NumFrames, NumMarkers, Units, OrigDataRate, …), a marker-name row
// ("Frame#", "Time", then each name followed by two empty cells), a coordinate row (X1 Y1 Z1 …),
// then one row per frame. Numbers are parsed with std::from_chars (locale-independent).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <set>
#include <system_error>
#include <vector>

#include "keypoints_detail.hpp"

namespace keyrig::io::keypoints_detail {

namespace {

using keypoints::KeypointClip;

struct Cell {
  std::string_view text;  // trimmed of spaces
  std::size_t column;     // 1-based character column
};

std::vector<Cell> split_tabs(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    std::size_t end = line.find('\t', start);
    if (end == std::string_view::npos) end = line.size();
    std::string_view c = line.substr(start, end - start);
    std::size_t col = start + 1;
    while (!c.empty() && c.front() == ' ') {
      c.remove_prefix(1);
      ++col;
    }
    while (!c.empty() && c.back() == ' ') c.remove_suffix(1);
    cells.push_back(Cell{c, col});
    if (end == line.size()) break;
    start = end + 1;
  }
  return cells;
}

std::string lower(std::string_view s) {
  std::string out;
  for (char c : s) out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  return out;
}

class TrcReader {
 public:
  TrcReader(std::string_view text, const std::string& name, const KeypointReadOptions& options)
      : name_(name), options_(options) {
    std::size_t start = 0;
    while (start <= text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      std::string_view l = text.substr(start, end - start);
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      lines_.push_back(l);
      if (end == text.size()) break;
      start = end + 1;
    }
  }

  Result<KeypointClip> read();

 private:
  std::string name_;
  const KeypointReadOptions& options_;
  std::vector<std::string_view> lines_;

  std::string where(std::size_t line, std::size_t column = 0) const {
    std::string w = name_ + ":" + std::to_string(line + 1);
    if (column > 0) w += ":" + std::to_string(column);
    return w;
  }
  Error fail(ErrorCode code, std::size_t line, std::size_t column, const std::string& msg) const {
    return make_error(code, msg, where(line, column));
  }
  Result<double> number(const Cell& c, std::size_t line, const std::string& what) const {
    std::string_view s = c.text;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    const std::string found = "\"" + std::string(c.text.substr(0, 40)) + "\"";
    if (ec == std::errc::result_out_of_range)
      return fail(ErrorCode::Format, line, c.column, "expected a finite number for " + what + ", found " + found);
    if (s.empty() || ec != std::errc() || ptr != s.data() + s.size())
      return fail(ErrorCode::Parse, line, c.column, "expected a number for " + what + ", found " + found);
    if (!std::isfinite(v))
      return fail(ErrorCode::Format, line, c.column, "expected a finite number for " + what + ", found " + found);
    return v;
  }
};

Result<KeypointClip> TrcReader::read() {
  const std::string up = options_.marker_up.empty() ? "+y" : options_.marker_up;
  if (up != "+y" && up != "+z")
    return make_error(ErrorCode::InvalidArgument, "marker_up must be \"+y\" or \"+z\", got \"" + up + "\"", name_);
  if (lines_.empty() || lines_[0].rfind("PathFileType", 0) != 0)
    return fail(ErrorCode::Parse, 0, 1, "not a TRC file: the first line must start with \"PathFileType\"");
  if (lines_.size() < 5)
    return fail(ErrorCode::Parse, lines_.size() - 1, 0, "the TRC header is cut off (it needs 5 lines)");
  // Lines 2 and 3: keys and values.
  const auto keys = split_tabs(lines_[1]);
  const auto values = split_tabs(lines_[2]);
  auto value_of = [&](const char* key) -> const Cell* {
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i].text == key) return i < values.size() && !values[i].text.empty() ? &values[i] : nullptr;
    return nullptr;
  };
  auto required = [&](const char* key) -> Result<const Cell*> {
    const Cell* c = value_of(key);
    if (!c) return fail(ErrorCode::Format, 1, 0, std::string("the header has no ") + key + " value");
    return c;
  };
  auto rate_cell = required("DataRate");
  if (!rate_cell) return rate_cell.error();
  auto rate = number(**rate_cell, 2, "DataRate");
  if (!rate) return rate.error();
  if (!(*rate > 0.0)) return fail(ErrorCode::Format, 2, (*rate_cell)->column, "DataRate must be positive");
  auto frames_cell = required("NumFrames");
  if (!frames_cell) return frames_cell.error();
  auto frames_d = number(**frames_cell, 2, "NumFrames");
  if (!frames_d) return frames_d.error();
  auto markers_cell = required("NumMarkers");
  if (!markers_cell) return markers_cell.error();
  auto markers_d = number(**markers_cell, 2, "NumMarkers");
  if (!markers_d) return markers_d.error();
  if (*frames_d < 1 || *frames_d != std::floor(*frames_d))
    return fail(ErrorCode::Format, 2, (*frames_cell)->column, "NumFrames must be a whole number ≥ 1");
  if (*markers_d < 1 || *markers_d != std::floor(*markers_d))
    return fail(ErrorCode::Format, 2, (*markers_cell)->column, "NumMarkers must be a whole number ≥ 1");
  if (*frames_d > static_cast<double>(options_.limits.max_frames))
    return fail(ErrorCode::Limit, 2, (*frames_cell)->column,
                "NumFrames is over the limit of " + std::to_string(options_.limits.max_frames));
  if (*markers_d > options_.limits.max_points)
    return fail(ErrorCode::Limit, 2, (*markers_cell)->column,
                "NumMarkers is over the limit of " + std::to_string(options_.limits.max_points));
  const auto num_frames = static_cast<std::size_t>(*frames_d);
  const auto num_markers = static_cast<std::size_t>(*markers_d);
  auto units_cell = required("Units");
  if (!units_cell) return units_cell.error();
  const std::string units = lower((*units_cell)->text);
  double mpu = 0.0;
  if (units == "mm" || units == "millimeters" || units == "millimetres") mpu = 0.001;
  else if (units == "cm" || units == "centimeters" || units == "centimetres") mpu = 0.01;
  else if (units == "m" || units == "meters" || units == "metres") mpu = 1.0;
  else
    return fail(ErrorCode::Format, 2, (*units_cell)->column,
                "unknown Units \"" + std::string((*units_cell)->text) + "\" (expected mm, cm or m)");

  // Line 4: Frame#, Time, then each marker name in the first of its three columns.
  const auto name_cells = split_tabs(lines_[3]);
  if (name_cells.size() < 2 || name_cells[0].text != "Frame#" || name_cells[1].text != "Time")
    return fail(ErrorCode::Format, 3, 1, "expected the marker-name row to start with \"Frame#\" and \"Time\"");
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (std::size_t i = 2; i < name_cells.size(); ++i) {
    const Cell& c = name_cells[i];
    if ((i - 2) % 3 != 0) {
      if (!c.text.empty())
        return fail(ErrorCode::Format, 3, c.column,
                    "marker name \"" + std::string(c.text) + "\" is not in the first of its marker's three columns");
      continue;
    }
    if (c.text.empty()) {
      // Trailing empty cells are fine; an empty name between names is not.
      bool rest_empty = true;
      for (std::size_t k = i; k < name_cells.size(); ++k) rest_empty = rest_empty && name_cells[k].text.empty();
      if (rest_empty) break;
      return fail(ErrorCode::Format, 3, c.column, "empty marker name");
    }
    if (!seen.insert(std::string(c.text)).second)
      return fail(ErrorCode::Format, 3, c.column, "marker \"" + std::string(c.text) + "\" appears twice");
    names.emplace_back(c.text);
  }
  if (names.size() != num_markers)
    return fail(ErrorCode::Format, 3, 0,
                "NumMarkers is " + std::to_string(num_markers) + " but the name row has " +
                    std::to_string(names.size()) + " markers");
  // Line 5: X1 Y1 Z1 X2 … (checked for the axis letters only; the numbers are not used).
  const auto axis_cells = split_tabs(lines_[4]);
  for (std::size_t m = 0; m < num_markers; ++m)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t i = 2 + 3 * m + k;
      const char expect = "XYZ"[k];
      if (i >= axis_cells.size() || axis_cells[i].text.empty() ||
          std::toupper(static_cast<unsigned char>(axis_cells[i].text.front())) != expect)
        return fail(ErrorCode::Format, 4, i < axis_cells.size() ? axis_cells[i].column : 0,
                    std::string("expected ") + expect + std::to_string(m + 1) + " for marker " + names[m]);
    }

  KeypointClip clip;
  clip.layout = "custom";
  clip.names = std::move(names);
  clip.fps = *rate;
  clip.source = name_;
  const bool z_up = up == "+z";
  const std::size_t cells_expected = 2 + 3 * num_markers;
  for (std::size_t l = 5; l < lines_.size(); ++l) {
    const std::string_view line = lines_[l];
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;  // blank
    if (clip.times_s.size() >= num_frames)
      return fail(ErrorCode::Format, l, 0,
                  "more data rows than NumFrames (" + std::to_string(num_frames) + ")");
    auto cells = split_tabs(line);
    while (cells.size() > cells_expected && cells.back().text.empty()) cells.pop_back();
    if (cells.size() != cells_expected)
      return fail(ErrorCode::Format, l, 0,
                  "expected " + std::to_string(cells_expected) + " cells (Frame#, Time, 3 per marker), got " +
                      std::to_string(cells.size()));
    auto frame = number(cells[0], l, "Frame#");
    if (!frame) return frame.error();
    auto t = number(cells[1], l, "Time");
    if (!t) return t.error();
    if (!clip.times_s.empty() && !(*t > clip.times_s.back()))
      return fail(ErrorCode::Format, l, cells[1].column,
                  "times must increase: " + std::string(cells[1].text) + " after " + std::to_string(clip.times_s.back()));
    clip.times_s.push_back(*t);
    for (std::size_t m = 0; m < num_markers; ++m) {
      const Cell* xyz[3] = {&cells[2 + 3 * m], &cells[3 + 3 * m], &cells[4 + 3 * m]};
      const int empty = static_cast<int>(xyz[0]->text.empty()) + static_cast<int>(xyz[1]->text.empty()) +
                        static_cast<int>(xyz[2]->text.empty());
      if (empty == 3) {
        clip.positions.push_back(math::Vec3::Zero());
        clip.confidence.push_back(0.0f);
        continue;
      }
      if (empty != 0)
        return fail(ErrorCode::Format, l, xyz[0]->column,
                    "marker " + clip.names[m] + " has some coordinates empty and some not");
      double v[3];
      for (int k = 0; k < 3; ++k) {
        auto x = number(*xyz[k], l, clip.names[m] + " " + "XYZ"[k]);
        if (!x) return x.error();
        v[k] = *x;
      }
      const math::Vec3 p = to_keyrig_axes(v[0], v[1], v[2], mpu, z_up);
      if (!p.allFinite()) return fail(ErrorCode::Format, l, xyz[0]->column, "coordinate overflows after unit conversion");
      clip.positions.push_back(p);
      clip.confidence.push_back(1.0f);
    }
  }
  if (clip.times_s.size() != num_frames)
    return fail(ErrorCode::Format, lines_.size() - 1, 0,
                "NumFrames is " + std::to_string(num_frames) + " but the file has " +
                    std::to_string(clip.times_s.size()) + " data rows");
  return clip;
}

}  // namespace

bool looks_like_trc(std::string_view text) { return text.rfind("PathFileType", 0) == 0; }

Result<KeypointClip> read_trc(std::string_view text, const std::string& name, const KeypointReadOptions& options) {
  return TrcReader(text, name, options).read();
}

}  // namespace keyrig::io::keypoints_detail
