// Wide keypoint CSV. docs/formats.md, "Keypoint files".
// Plain comma-separated cells (no quoting); numbers are parsed with std::from_chars, which is
// locale-independent, so "1,5" can never be read as one and a half.
#include <charconv>
#include <cmath>
#include <set>
#include <system_error>

#include "keypoints_detail.hpp"
#include "keyrig/keypoints/frame_rate.hpp"
#include "keyrig/keypoints/layouts.hpp"

namespace keyrig::io::keypoints_detail {

namespace {

using keypoints::KeypointClip;

constexpr double kDefaultFps = 30.0;

struct Cell {
  std::string_view text;  // trimmed of spaces and tabs
  std::size_t column;     // 1-based character column of the cell's first character
};

std::vector<Cell> split_cells(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    std::size_t end = line.find(',', start);
    if (end == std::string_view::npos) end = line.size();
    std::string_view c = line.substr(start, end - start);
    std::size_t col = start + 1;
    while (!c.empty() && (c.front() == ' ' || c.front() == '\t')) {
      c.remove_prefix(1);
      ++col;
    }
    while (!c.empty() && (c.back() == ' ' || c.back() == '\t')) c.remove_suffix(1);
    cells.push_back(Cell{c, col});
    if (end == line.size()) break;
    start = end + 1;
  }
  return cells;
}

std::string quote_cell(std::string_view s) {
  std::string q(s.substr(0, 40));
  if (s.size() > 40) q += "...";
  return "\"" + q + "\"";
}

class CsvReader {
 public:
  CsvReader(const std::string& name, const KeypointReadOptions& options)
      : name_(name), options_(options) {}

  std::string where(std::int64_t line, std::size_t column = 0) const {
    std::string w = name_ + ":" + std::to_string(line);
    if (column > 0) w += ":" + std::to_string(column);
    return w;
  }

  // A finite number, or an error: Parse for text that is not a number, Format for NaN/Inf.
  Result<double> number(const Cell& c, std::int64_t line, const char* what) const {
    std::string_view s = c.text;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range)
      return make_error(ErrorCode::Format,
                        std::string("expected a finite number for ") + what + ", found " +
                            quote_cell(c.text) + " (out of range for a double)",
                        where(line, c.column));
    if (ec != std::errc() || ptr != s.data() + s.size() || s.empty())
      return make_error(ErrorCode::Parse,
                        std::string("expected a number for ") + what + ", found " + quote_cell(c.text),
                        where(line, c.column));
    if (!std::isfinite(v))
      return make_error(ErrorCode::Format,
                        std::string("expected a finite number for ") + what + ", found " +
                            quote_cell(c.text),
                        where(line, c.column));
    return v;
  }

  Result<KeypointClip> read(std::string_view text) {
    if (!(options_.csv_metres_per_unit > 0.0) || !std::isfinite(options_.csv_metres_per_unit))
      return make_error(ErrorCode::InvalidArgument,
                        "csv_metres_per_unit must be a positive finite number, found " +
                            std::to_string(options_.csv_metres_per_unit),
                        name_);
    if (options_.csv_up != "+y" && options_.csv_up != "+z")
      return make_error(ErrorCode::InvalidArgument,
                        "csv_up must be \"+y\" or \"+z\", found " + quote_cell(options_.csv_up), name_);
    const double scale = options_.csv_metres_per_unit;
    const bool z_up = options_.csv_up == "+z";

    KeypointClip clip;
    clip.source = name_;
    std::vector<bool> has_conf;  // per point: a <name>_c column follows its _z column
    std::size_t column_count = 0;
    bool header_done = false;
    std::size_t pos = 0;
    std::int64_t line_no = 0;
    text = strip_bom(text);
    while (pos < text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (!header_done) {
        KEYRIG_TRY_STATUS(read_header(line, line_no, clip, has_conf));
        column_count = 2;
        for (bool c : has_conf) column_count += c ? 4 : 3;
        header_done = true;
        continue;
      }
      if (line.find_first_not_of(" \t") == std::string_view::npos) continue;  // blank line
      if (clip.frame_count() >= options_.limits.max_frames)
        return make_error(ErrorCode::Limit,
                          "more than " + std::to_string(options_.limits.max_frames) +
                              " frames (the limit)",
                          where(line_no));
      const std::vector<Cell> cells = split_cells(line);
      if (cells.size() != column_count)
        return make_error(ErrorCode::Format,
                          "expected " + std::to_string(column_count) +
                              " columns (as in the header), found " + std::to_string(cells.size()),
                          where(line_no));
      KEYRIG_TRY_STATUS(read_row(cells, line_no, scale, z_up, has_conf, clip));
    }
    if (!header_done)
      return make_error(ErrorCode::Format, "expected a header line starting with \"frame,time,\", found an empty file",
                        where(1));
    if (clip.times_s.empty())
      return make_error(ErrorCode::Format, "expected at least one frame row after the header, found 0",
                        where(line_no));
    clip.fps = keypoints::sample_fps(clip.times_s, kDefaultFps);
    return clip;
  }

 private:
  Status read_header(std::string_view line, std::int64_t line_no, KeypointClip& clip,
                     std::vector<bool>& has_conf) const {
    const std::vector<Cell> cells = split_cells(line);
    if (cells.size() < 2 || cells[0].text != "frame" || cells[1].text != "time")
      return make_error(ErrorCode::Format,
                        "expected a header starting with \"frame,time,\", found " + quote_cell(line),
                        where(line_no, 1));
    std::set<std::string, std::less<>> seen;
    std::size_t i = 2;
    while (i < cells.size()) {
      const std::string_view x = cells[i].text;
      if (x.size() < 3 || x.substr(x.size() - 2) != "_x")
        return make_error(ErrorCode::Format,
                          "expected a column \"<name>_x\", found " + quote_cell(x),
                          where(line_no, cells[i].column));
      const std::string base(x.substr(0, x.size() - 2));
      for (const char* axis : {"_y", "_z"}) {
        ++i;
        if (i >= cells.size() || cells[i].text != base + axis)
          return make_error(ErrorCode::Format,
                            "expected column \"" + base + axis + "\", found " +
                                (i < cells.size() ? quote_cell(cells[i].text) : std::string("end of line")),
                            where(line_no, i < cells.size() ? cells[i].column : line.size() + 1));
      }
      ++i;
      const bool c = i < cells.size() && cells[i].text == base + "_c";
      if (c) ++i;
      if (!seen.insert(base).second)
        return make_error(ErrorCode::Format, "duplicate point name \"" + base + "\"",
                          where(line_no, cells[i - (c ? 4 : 3)].column));
      if (static_cast<std::int64_t>(clip.names.size()) >= options_.limits.max_points)
        return make_error(ErrorCode::Limit,
                          "more than " + std::to_string(options_.limits.max_points) +
                              " points (the limit)",
                          where(line_no, cells[i - (c ? 4 : 3)].column));
      clip.names.push_back(base);
      has_conf.push_back(c);
    }
    if (clip.names.empty())
      return make_error(ErrorCode::Format,
                        "expected at least one point (columns <name>_x,<name>_y,<name>_z), found none",
                        where(line_no));
    clip.layout = "custom";
    for (keypoints::Layout l :
         {keypoints::Layout::MediaPipe33, keypoints::Layout::H36M17, keypoints::Layout::Coco17,
          keypoints::Layout::Body25})
      if (keypoints::layout_name_strings(l) == clip.names) clip.layout = std::string(keypoints::layout_id(l));
    return Ok{};
  }

  Status read_row(const std::vector<Cell>& cells, std::int64_t line_no, double scale, bool z_up,
                  const std::vector<bool>& has_conf, KeypointClip& clip) const {
    {
      std::int64_t frame = 0;
      const std::string_view s = cells[0].text;
      const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), frame);
      if (ec != std::errc() || ptr != s.data() + s.size() || s.empty())
        return make_error(ErrorCode::Parse, "expected an integer frame number, found " + quote_cell(s),
                          where(line_no, cells[0].column));
    }
    Result<double> t = number(cells[1], line_no, "time");
    if (!t) return t.error();
    if (!clip.times_s.empty() && !(*t > clip.times_s.back()))
      return make_error(ErrorCode::Format,
                        "times must increase: expected a time greater than " +
                            Json(clip.times_s.back()).dump() + " (previous row), found " +
                            Json(*t).dump(),
                        where(line_no, cells[1].column));
    std::size_t c = 2;
    for (std::size_t p = 0; p < clip.names.size(); ++p) {
      const Cell* xyz[3] = {&cells[c], &cells[c + 1], &cells[c + 2]};
      const Cell* conf = has_conf[p] ? &cells[c + 3] : nullptr;
      c += has_conf[p] ? 4 : 3;
      const int empty = int(xyz[0]->text.empty()) + int(xyz[1]->text.empty()) + int(xyz[2]->text.empty());
      if (empty == 3) {
        // Missing point. A confidence cell may be empty or 0, nothing else.
        if (conf && !conf->text.empty()) {
          Result<double> cv = number(*conf, line_no, "confidence");
          if (!cv) return cv.error();
          if (*cv != 0.0)
            return make_error(ErrorCode::Format,
                              "point \"" + clip.names[p] + "\" has no coordinates but confidence " +
                                  quote_cell(conf->text) + " (expected empty or 0)",
                              where(line_no, conf->column));
        }
        clip.positions.emplace_back(0.0, 0.0, 0.0);
        clip.confidence.push_back(0.0f);
        continue;
      }
      double v[3] = {0.0, 0.0, 0.0};
      for (int k = 0; k < 3; ++k) {
        if (xyz[k]->text.empty())
          return make_error(ErrorCode::Format,
                            "point \"" + clip.names[p] +
                                "\" is partly empty: expected all of x, y, z or none",
                            where(line_no, xyz[k]->column));
        Result<double> r = number(*xyz[k], line_no, "a coordinate");
        if (!r) return r.error();
        v[k] = *r;
      }
      double cv = 1.0;
      if (conf && !conf->text.empty()) {
        Result<double> r = number(*conf, line_no, "confidence");
        if (!r) return r.error();
        if (!(*r >= 0.0 && *r <= 1.0))
          return make_error(ErrorCode::Format,
                            "expected confidence in [0, 1], found " + quote_cell(conf->text),
                            where(line_no, conf->column));
        cv = *r;
      }
      const math::Vec3 pos = to_keyrig_axes(v[0], v[1], v[2], scale, z_up);
      if (!pos.allFinite())
        return make_error(ErrorCode::Format, "point overflows to infinity after unit conversion",
                          where(line_no, xyz[0]->column));
      clip.positions.push_back(pos);
      clip.confidence.push_back(static_cast<float>(cv));
    }
    clip.times_s.push_back(*t);
    return Ok{};
  }

  const std::string& name_;
  const KeypointReadOptions& options_;
};

}  // namespace

Result<KeypointClip> read_csv(std::string_view text, const std::string& name,
                              const KeypointReadOptions& options) {
  return CsvReader(name, options).read(text);
}

}  // namespace keyrig::io::keypoints_detail
