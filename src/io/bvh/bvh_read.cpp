// BVH reader: tokenise the HIERARCHY iteratively (no recursion, so deep files cannot overflow the
// stack), then read the MOTION rows line by line so that row errors can name their line.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <system_error>

#include "bvh_internal.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/math/conventions.hpp"

namespace keyrig::io {
namespace {

struct Token {
  std::string_view text;  // empty at end of input
  int line = 0;
  int column = 0;
};

class Cursor {
 public:
  Cursor(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  Token next() {
    skip_space();
    Token t;
    t.line = line_;
    t.column = static_cast<int>(pos_ - line_start_) + 1;
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    t.text = text_.substr(begin, pos_ - begin);
    return t;
  }

  // The rest of the current line, trimmed (for joint names, which may contain spaces).
  Token rest_of_line() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    Token t;
    t.line = line_;
    t.column = static_cast<int>(pos_ - line_start_) + 1;
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    std::string_view s = text_.substr(begin, pos_ - begin);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    t.text = s;
    return t;
  }

  // Moves past the end of the current line. Returns false at end of input.
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    if (pos_ < text_.size()) new_line();
  }

  // The next whole line (without its line end) and its number; false at end of input.
  bool next_line(std::string_view& out_line, int& out_number) {
    if (pos_ >= text_.size()) return false;
    const std::size_t begin = pos_;
    out_number = line_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    out_line = text_.substr(begin, pos_ - begin);
    if (!out_line.empty() && out_line.back() == '\r') out_line.remove_suffix(1);
    if (pos_ < text_.size()) new_line();
    return true;
  }

  std::string where(const Token& t) const {
    return name_ + ":" + std::to_string(t.line) + ":" + std::to_string(t.column);
  }
  std::string where_line(int line) const { return name_ + ":" + std::to_string(line); }

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

 private:
  void new_line() {
    ++pos_;
    ++line_;
    line_start_ = pos_;
  }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') {
        new_line();
      } else {
        ++pos_;
      }
    }
  }

  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  int line_ = 1;
  std::size_t line_start_ = 0;
};

std::string quoted(std::string_view s) {
  if (s.empty()) return "end of file";
  std::string out = "'";
  out.append(s.substr(0, 40));
  if (s.size() > 40) out += "...";
  out += "'";
  return out;
}

// Locale-independent number; accepts a leading '+'. false when the token is not a number.
bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const std::from_chars_result r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

bool parse_int64(std::string_view s, std::int64_t& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const std::from_chars_result r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

bool channel_from_name(std::string_view s, BvhChannel& out) {
  static constexpr std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::Xposition}, {"Yposition", BvhChannel::Yposition},
      {"Zposition", BvhChannel::Zposition}, {"Xrotation", BvhChannel::Xrotation},
      {"Yrotation", BvhChannel::Yrotation}, {"Zrotation", BvhChannel::Zrotation}};
  for (const auto& [name, ch] : kNames) {
    if (s == name) {
      out = ch;
      return true;
    }
  }
  return false;
}

struct ParsedJoint {
  std::string name;
  int parent = -1;
  math::Vec3 offset_units = math::Vec3::Zero();
  bool has_offset = false;
  bool has_channels = false;
  std::vector<BvhChannel> channels;
  bool has_end_site = false;
  math::Vec3 end_site_units = math::Vec3::Zero();
  int child_count = 0;
  Token open;  // the ROOT/JOINT keyword, for messages
};

class Reader {
 public:
  Reader(std::string_view text, const std::string& name, const BvhReadOptions& options)
      : cur_(text, name), name_(name), options_(options) {}

  Result<BvhClip> run() {
    KEYRIG_TRY_STATUS(parse_hierarchy());
    KEYRIG_TRY_STATUS(parse_motion());
    return convert();
  }

 private:
  Error parse_error(const Token& t, const std::string& expected) const {
    return make_error(ErrorCode::Parse, "expected " + expected + ", found " + quoted(t.text),
                      cur_.where(t));
  }

  Status expect(std::string_view word) {
    const Token t = cur_.next();
    if (t.text != word) return parse_error(t, "'" + std::string(word) + "'");
    return Ok{};
  }

  Status read_vec3(math::Vec3& out) {
    for (int a = 0; a < 3; ++a) {
      const Token t = cur_.next();
      double v = 0.0;
      if (!parse_double(t.text, v)) return parse_error(t, "a number");
      if (!std::isfinite(v)) {
        return make_error(ErrorCode::Format, "expected a finite number, found " + quoted(t.text),
                          cur_.where(t));
      }
      out[a] = v;
    }
    return Ok{};
  }

  Status open_joint(const Token& keyword, int parent) {
    if (static_cast<std::int64_t>(joints_.size()) >= options_.limits.max_joints) {
      return make_error(
          ErrorCode::Limit,
          "more than " + std::to_string(options_.limits.max_joints) + " joints (limits.max_joints)",
          cur_.where(keyword));
    }
    Token name = cur_.rest_of_line();
    // Some writers put the brace on the name line ("JOINT Hips {").
    bool brace_on_line = false;
    if (name.text.size() > 1 && name.text.back() == '{') {
      brace_on_line = true;
      name.text.remove_suffix(1);
      while (!name.text.empty() && (name.text.back() == ' ' || name.text.back() == '\t')) {
        name.text.remove_suffix(1);
      }
    }
    if (name.text.empty() || name.text == "{") return parse_error(name, "a joint name");
    ParsedJoint j;
    j.name = std::string(name.text);
    j.parent = parent;
    j.open = keyword;
    if (parent >= 0) ++joints_[static_cast<std::size_t>(parent)].child_count;
    joints_.push_back(std::move(j));
    if (!brace_on_line) KEYRIG_TRY_STATUS(expect("{"));
    stack_.push_back(static_cast<int>(joints_.size()) - 1);
    return Ok{};
  }

  Status parse_channels(ParsedJoint& j, const Token& keyword) {
    if (j.has_channels) {
      return make_error(ErrorCode::Format, "joint '" + j.name + "' has two CHANNELS lines",
                        cur_.where(keyword));
    }
    j.has_channels = true;
    const Token count = cur_.next();
    std::int64_t n = 0;
    if (!parse_int64(count.text, n)) return parse_error(count, "a channel count");
    if (n < 0 || n > 6) {
      return make_error(ErrorCode::Format,
                        "expected 0 to 6 channels, got " + std::string(count.text),
                        cur_.where(count));
    }
    for (std::int64_t c = 0; c < n; ++c) {
      const Token t = cur_.next();
      BvhChannel ch{};
      if (!channel_from_name(t.text, ch)) {
        return make_error(ErrorCode::Format,
                          "unknown channel " + quoted(t.text) +
                              " (expected Xposition, Yposition, Zposition, Xrotation, Yrotation "
                              "or Zrotation; CHANNELS declared " +
                              std::to_string(n) + ")",
                          cur_.where(t));
      }
      for (const BvhChannel prev : j.channels) {
        if (prev == ch) {
          return make_error(
              ErrorCode::Format,
              "channel " + quoted(t.text) + " appears twice in joint '" + j.name + "'",
              cur_.where(t));
        }
      }
      j.channels.push_back(ch);
    }
    return Ok{};
  }

  Status parse_end_site(ParsedJoint& j) {
    KEYRIG_TRY_STATUS(expect("Site"));
    KEYRIG_TRY_STATUS(expect("{"));
    KEYRIG_TRY_STATUS(expect("OFFSET"));
    math::Vec3 v = math::Vec3::Zero();
    KEYRIG_TRY_STATUS(read_vec3(v));
    const Token close = cur_.next();
    if (close.text != "}") return parse_error(close, "'}' closing the End Site");
    if (!j.has_end_site) {  // a second End Site is legal but rare; the first gives the tail
      j.has_end_site = true;
      j.end_site_units = v;
    }
    return Ok{};
  }

  Status parse_hierarchy() {
    const Token first = cur_.next();
    if (first.text != "HIERARCHY") return parse_error(first, "'HIERARCHY'");
    const Token root = cur_.next();
    if (root.text != "ROOT") return parse_error(root, "'ROOT'");
    KEYRIG_TRY_STATUS(open_joint(root, -1));
    while (!stack_.empty()) {
      const Token t = cur_.next();
      const int top = stack_.back();
      ParsedJoint& j = joints_[static_cast<std::size_t>(top)];
      if (t.text == "OFFSET") {
        if (j.has_offset) {
          return make_error(ErrorCode::Format, "joint '" + j.name + "' has two OFFSET lines",
                            cur_.where(t));
        }
        j.has_offset = true;
        KEYRIG_TRY_STATUS(read_vec3(j.offset_units));
      } else if (t.text == "CHANNELS") {
        KEYRIG_TRY_STATUS(parse_channels(j, t));
      } else if (t.text == "JOINT") {
        KEYRIG_TRY_STATUS(open_joint(t, top));
      } else if (t.text == "End") {
        KEYRIG_TRY_STATUS(parse_end_site(j));
      } else if (t.text == "}") {
        if (!j.has_offset) {
          return make_error(ErrorCode::Format, "joint '" + j.name + "' has no OFFSET",
                            cur_.where(j.open));
        }
        stack_.pop_back();
      } else if (t.text.empty()) {
        return make_error(ErrorCode::Parse,
                          "unexpected end of file: " + std::to_string(stack_.size()) +
                              " '{' not closed (innermost: joint '" + j.name + "')",
                          cur_.where(t));
      } else if (t.text == "ROOT" || t.text == "MOTION") {
        return make_error(ErrorCode::Parse,
                          "expected '}' closing joint '" + j.name + "', found " + quoted(t.text) +
                              " (unbalanced braces)",
                          cur_.where(t));
      } else {
        return parse_error(t, "OFFSET, CHANNELS, JOINT, End Site or '}' in joint '" + j.name + "'");
      }
    }
    const Token after = cur_.next();
    if (after.text == "ROOT") {
      return make_error(
          ErrorCode::Unsupported,
          "multiple roots are not supported: a second ROOT follows '" + joints_.front().name + "'",
          cur_.where(after));
    }
    if (after.text == "}") {
      return make_error(ErrorCode::Parse, "unbalanced braces: '}' without a matching '{'",
                        cur_.where(after));
    }
    if (after.text != "MOTION") return parse_error(after, "'MOTION' after the hierarchy");
    return Ok{};
  }

  // "Frames:" or "Frames :"; same for "Time:".
  Status expect_label(std::string_view word) {
    const Token t = cur_.next();
    const std::string with_colon = std::string(word) + ":";
    if (t.text == with_colon) return Ok{};
    if (t.text == word) return expect(":");
    return parse_error(t, "'" + with_colon + "'");
  }

  Status parse_motion() {
    KEYRIG_TRY_STATUS(expect_label("Frames"));
    const Token frames_tok = cur_.next();
    std::int64_t frames = 0;
    if (!parse_int64(frames_tok.text, frames)) return parse_error(frames_tok, "a frame count");
    if (frames < 1) {
      return make_error(ErrorCode::Format,
                        "expected Frames ≥ 1, got " + std::string(frames_tok.text),
                        cur_.where(frames_tok));
    }
    if (frames > options_.limits.max_frames) {
      return make_error(ErrorCode::Limit,
                        "Frames " + std::string(frames_tok.text) + " exceeds limits.max_frames " +
                            std::to_string(options_.limits.max_frames),
                        cur_.where(frames_tok));
    }
    const Token frame = cur_.next();
    if (frame.text != "Frame") return parse_error(frame, "'Frame Time:'");
    KEYRIG_TRY_STATUS(expect_label("Time"));
    const Token time_tok = cur_.next();
    double dt = 0.0;
    if (!parse_double(time_tok.text, dt)) return parse_error(time_tok, "a frame time in seconds");
    if (!std::isfinite(dt) || !(dt > 0.0)) {
      return make_error(ErrorCode::Format,
                        "expected Frame Time > 0 seconds, got " + std::string(time_tok.text),
                        cur_.where(time_tok));
    }
    frames_ = frames;
    frame_time_s_ = dt;
    cur_.skip_line();

    std::size_t per_row = 0;
    for (const ParsedJoint& j : joints_) per_row += j.channels.size();
    if (per_row == 0) {
      return make_error(ErrorCode::Format, "the hierarchy declares no channels",
                        cur_.where(frames_tok));
    }
    std::string_view line;
    int line_no = 0;
    std::int64_t rows = 0;
    std::vector<std::string_view> cells;
    while (cur_.next_line(line, line_no)) {
      cells.clear();
      std::size_t p = 0;
      while (p < line.size()) {
        while (p < line.size() && Cursor::is_space(line[p])) ++p;
        const std::size_t b = p;
        while (p < line.size() && !Cursor::is_space(line[p])) ++p;
        if (p > b) cells.push_back(line.substr(b, p - b));
      }
      if (cells.empty()) continue;
      if (rows >= frames_) {
        return make_error(
            ErrorCode::Format,
            "Frames says " + std::to_string(frames_) + " but there are more data rows",
            cur_.where_line(line_no));
      }
      if (cells.size() != per_row) {
        return make_error(ErrorCode::Format,
                          "wrong number of values on data row " + std::to_string(rows) +
                              ": expected " + std::to_string(per_row) + ", got " +
                              std::to_string(cells.size()),
                          cur_.where_line(line_no));
      }
      for (const std::string_view cell : cells) {
        double v = 0.0;
        const int column = static_cast<int>(cell.data() - line.data()) + 1;
        const std::string where = cur_.where_line(line_no) + ":" + std::to_string(column);
        if (!parse_double(cell, v)) {
          return make_error(ErrorCode::Parse, "expected a number, found " + quoted(cell), where);
        }
        if (!std::isfinite(v)) {
          return make_error(ErrorCode::Format, "expected a finite number, found " + quoted(cell),
                            where);
        }
        values_.push_back(v);
      }
      ++rows;
    }
    if (rows != frames_) {
      return make_error(ErrorCode::Format,
                        "Frames says " + std::to_string(frames_) + " but found " +
                            std::to_string(rows) + " data rows",
                        cur_.where(frames_tok));
    }
    per_row_ = per_row;
    return Ok{};
  }

  Result<BvhClip> convert() {
    const double unit = options_.metres_per_unit;
    skeleton::SkeletonDesc desc;
    desc.where = name_;
    desc.joints.reserve(joints_.size());
    for (const ParsedJoint& pj : joints_) {
      skeleton::JointDesc jd;
      jd.name = pj.name;
      jd.parent = pj.parent;
      jd.rest_local.translation = pj.offset_units * unit;
      if (pj.has_end_site && pj.child_count == 0)
        jd.tail_local = math::Vec3(pj.end_site_units * unit);
      jd.source_index = static_cast<int>(desc.joints.size());
      if (pj.parent < 0 && options_.up == "+z")
        jd.world_from_root_parent = math::mat4_from_rows(math::Vec4(1, 0, 0, 0), math::Vec4(0, 0, 1, 0),
                                                         math::Vec4(0, -1, 0, 0), math::Vec4(0, 0, 0, 1));
      desc.joints.push_back(std::move(jd));
    }
    Result<skeleton::Skeleton> skel = skeleton::build_skeleton(desc);
    if (!skel) return skel.error();

    BvhClip clip;
    clip.skeleton = std::move(skel).value();
    clip.frame_time_s = frame_time_s_;
    clip.frame_count = static_cast<int>(frames_);
    clip.path = name_;
    clip.animation.name = file_stem(name_);
    const auto frame_count = static_cast<std::size_t>(frames_);
    std::vector<double> times(frame_count);
    for (std::size_t f = 0; f < frame_count; ++f) times[f] = static_cast<double>(f) * frame_time_s_;

    std::size_t first_value = 0;  // index of the joint's first value within a row
    for (std::size_t ji = 0; ji < joints_.size(); ++ji) {
      const ParsedJoint& pj = joints_[ji];
      clip.channels.push_back(pj.channels);
      bool has_position = false;
      for (const BvhChannel ch : pj.channels) has_position |= bvh_detail::position_axis(ch) >= 0;
      skeleton::Channel rot;
      rot.joint = static_cast<int>(ji);
      rot.path = skeleton::ChannelPath::Rotation;
      rot.times_s = times;
      rot.values.reserve(frame_count * 4);
      skeleton::Channel tr;
      tr.joint = static_cast<int>(ji);
      tr.path = skeleton::ChannelPath::Translation;
      if (has_position) {
        tr.times_s = times;
        tr.values.reserve(frame_count * 3);
      }
      for (std::size_t f = 0; f < frame_count; ++f) {
        const double* row = values_.data() + f * per_row_ + first_value;
        math::Quat q = math::Quat::Identity();
        math::Vec3 t = pj.offset_units;
        for (std::size_t c = 0; c < pj.channels.size(); ++c) {
          const int ra = bvh_detail::rotation_axis(pj.channels[c]);
          if (ra >= 0) {
            q = q * bvh_detail::axis_rotation(ra, math::rad_from_deg(row[c]));
          } else {
            t[bvh_detail::position_axis(pj.channels[c])] = row[c];
          }
        }
        q.normalize();
        rot.values.insert(rot.values.end(), {q.x(), q.y(), q.z(), q.w()});
        if (has_position)
          tr.values.insert(tr.values.end(), {t.x() * unit, t.y() * unit, t.z() * unit});
      }
      clip.animation.channels.push_back(std::move(rot));
      if (has_position) clip.animation.channels.push_back(std::move(tr));
      first_value += pj.channels.size();
    }
    return clip;
  }

  Cursor cur_;
  const std::string& name_;
  const BvhReadOptions& options_;
  std::vector<ParsedJoint> joints_;
  std::vector<int> stack_;
  std::int64_t frames_ = 0;
  double frame_time_s_ = 0.0;
  std::size_t per_row_ = 0;
  std::vector<double> values_;
};

}  // namespace

Status BvhReadOptions::validate() const {
  if (!std::isfinite(metres_per_unit) || !(metres_per_unit > 0.0)) {
    return make_error(
        ErrorCode::InvalidArgument,
        "metres_per_unit must be finite and > 0, got " + std::to_string(metres_per_unit),
        "BvhReadOptions.metres_per_unit");
  }
  if (up != "+y" && up != "+z")
    return make_error(ErrorCode::InvalidArgument, "up must be +y or +z, got '" + up + "'", "BvhReadOptions.up");
  return Ok{};
}

Result<BvhClip> read_bvh_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                     const BvhReadOptions& options) {
  KEYRIG_TRY_STATUS(options.validate());
  if (bytes.size() > options.limits.max_file_bytes) {
    return make_error(ErrorCode::Limit,
                      "file is " + std::to_string(bytes.size()) +
                          " bytes, limits.max_file_bytes is " +
                          std::to_string(options.limits.max_file_bytes),
                      name);
  }
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  Reader reader(text, name, options);
  return reader.run();
}

Result<BvhClip> read_bvh(const std::string& path, const BvhReadOptions& options) {
  KEYRIG_TRY_STATUS(options.validate());
  Result<std::vector<std::byte>> bytes = read_file(path, options.limits.max_file_bytes);
  if (!bytes) return bytes.error();
  return read_bvh_from_memory(*bytes, path, options);
}

}  // namespace keyrig::io
