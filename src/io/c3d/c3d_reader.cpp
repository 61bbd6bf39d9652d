// C3D reader: header, parameter section, point data (analog samples skipped).
// Layout references: the C3D file format user guide (c3d.org), "The C3D File Format" sections on
// the header (words 1–12), the parameter section (group/parameter records) and the 3D data.
#include "keyrig/io/c3d_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <new>
#include <optional>
#include <set>
#include <vector>

#include "io/keypoints/keypoints_detail.hpp"
#include "keyrig/io/file.hpp"

namespace keyrig::io {

namespace {

constexpr std::size_t kBlock = 512;
constexpr int kMaxParameters = 100000;

struct Param {
  int type = 0;                  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<std::size_t> dims;
  std::size_t offset = 0;        // of the data in the file
  std::size_t count = 1;         // elements
};

class Reader {
 public:
  Reader(std::span<const std::byte> bytes, std::string name, const C3dReadOptions& options)
      : b_(reinterpret_cast<const unsigned char*>(bytes.data())), n_(bytes.size()), name_(std::move(name)),
        opt_(options) {}

  Result<C3dClip> read();

 private:
  const unsigned char* b_;
  std::size_t n_;
  std::string name_;
  const C3dReadOptions& opt_;
  std::map<std::string, Param> params_;  // "GROUP:NAME"

  Error fail(ErrorCode code, const std::string& where, const std::string& msg) const {
    return make_error(code, msg, name_ + ": " + where);
  }
  std::uint16_t u16(std::size_t at) const {
    return static_cast<std::uint16_t>(b_[at] | (b_[at + 1] << 8));
  }
  std::int16_t i16(std::size_t at) const { return static_cast<std::int16_t>(u16(at)); }
  float f32(std::size_t at) const {
    float f;
    std::memcpy(&f, b_ + at, 4);  // Intel files only: little-endian like the host (x86/ARM)
    return f;
  }

  Status parse_parameters(std::size_t start);
  const Param* find(const std::string& key) const {
    auto it = params_.find(key);
    return it == params_.end() ? nullptr : &it->second;
  }
  // First value as a number (int16 read unsigned when `unsigned16`), or nullopt.
  std::optional<double> number(const std::string& key, bool unsigned16 = false) const {
    const Param* p = find(key);
    if (!p || p->count == 0) return std::nullopt;
    switch (p->type) {
      case 1: return static_cast<double>(b_[p->offset]);
      case 2: return unsigned16 ? static_cast<double>(u16(p->offset)) : static_cast<double>(i16(p->offset));
      case 4: return static_cast<double>(f32(p->offset));
      default: return std::nullopt;
    }
  }
  std::vector<std::string> strings(const std::string& key) const {
    std::vector<std::string> out;
    const Param* p = find(key);
    if (!p || p->type != -1) return out;
    const std::size_t len = p->dims.empty() ? 1 : p->dims[0];
    const std::size_t rows = len == 0 ? 0 : p->count / len;
    for (std::size_t r = 0; r < rows; ++r) {
      std::string s(reinterpret_cast<const char*>(b_ + p->offset + r * len), len);
      const std::size_t nul = s.find('\0');
      if (nul != std::string::npos) s.resize(nul);
      const std::size_t a = s.find_first_not_of(' ');
      const std::size_t e = s.find_last_not_of(' ');
      out.push_back(a == std::string::npos ? std::string() : s.substr(a, e - a + 1));
    }
    return out;
  }
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

Status Reader::parse_parameters(std::size_t start) {
  // Parameter section header: 2 reserved bytes, the number of 512-byte blocks, processor type.
  const std::size_t blocks = b_[start + 2];
  const std::size_t end = blocks == 0 ? n_ : std::min(n_, start + blocks * kBlock);
  std::map<int, std::string> groups;
  std::vector<std::pair<int, std::pair<std::string, Param>>> pending;
  std::size_t p = start + 4;
  for (int records = 0;; ++records) {
    if (records > kMaxParameters)
      return fail(ErrorCode::Limit, "parameter section", "more than " + std::to_string(kMaxParameters) + " records");
    if (p + 2 > end) break;  // ran into the end of the section: no more records
    const auto name_len = static_cast<std::int8_t>(b_[p]);
    const auto id = static_cast<std::int8_t>(b_[p + 1]);
    if (name_len == 0 || id == 0) break;  // end marker
    const auto len = static_cast<std::size_t>(std::abs(static_cast<int>(name_len)));
    const std::string where = "parameter section byte " + std::to_string(p);
    if (p + 2 + len + 2 > end) return fail(ErrorCode::Parse, where, "parameter record cut off by the end of the section");
    const std::string rec_name = upper(std::string(reinterpret_cast<const char*>(b_ + p + 2), len));
    const std::size_t off_pos = p + 2 + len;
    const std::int16_t next = i16(off_pos);
    if (id < 0) {
      groups[-static_cast<int>(id)] = rec_name;
    } else {
      std::size_t q = off_pos + 2;
      if (q + 2 > end) return fail(ErrorCode::Parse, where, "parameter '" + rec_name + "' cut off by the end of the section");
      Param prm;
      prm.type = static_cast<std::int8_t>(b_[q]);
      const std::size_t nd = b_[q + 1];
      if (prm.type != -1 && prm.type != 1 && prm.type != 2 && prm.type != 4)
        return fail(ErrorCode::Format, where,
                    "parameter '" + rec_name + "' has type " + std::to_string(prm.type) + " (expected -1, 1, 2 or 4)");
      q += 2;
      if (nd > 7)
        return fail(ErrorCode::Format, where,
                    "parameter '" + rec_name + "' has " + std::to_string(nd) + " dimensions (at most 7)");
      if (q + nd > end) return fail(ErrorCode::Parse, where, "parameter '" + rec_name + "' dimensions cut off");
      prm.count = 1;
      for (std::size_t d = 0; d < nd; ++d) {
        prm.dims.push_back(b_[q + d]);
        prm.count *= b_[q + d];  // nd ≤ 7: ≤ 255^7 < 2^56, no overflow
      }
      q += nd;
      const auto elem = static_cast<std::size_t>(std::abs(prm.type));
      if (prm.count > (end - q) / elem)
        return fail(ErrorCode::Parse, where,
                    "parameter '" + rec_name + "' holds " + std::to_string(prm.count * elem) +
                        " bytes, more than the section has left");
      prm.offset = q;
      pending.push_back({static_cast<int>(id), {rec_name, prm}});
    }
    if (next == 0) break;  // last record
    if (next < 0) return fail(ErrorCode::Format, where, "negative offset to the next parameter record");
    p = off_pos + static_cast<std::size_t>(next);
  }
  for (auto& [gid, np] : pending) {
    auto g = groups.find(gid);
    const std::string group = g == groups.end() ? "G" + std::to_string(gid) : g->second;
    params_.emplace(group + ":" + np.first, np.second);  // the first of a repeated name wins
  }
  return Ok{};
}

Result<C3dClip> Reader::read() {
  if (opt_.up != "+y" && opt_.up != "+z")
    return make_error(ErrorCode::InvalidArgument, "up must be \"+y\" or \"+z\", got \"" + opt_.up + "\"", name_);
  if (n_ > opt_.limits.max_file_bytes)
    return make_error(ErrorCode::Limit,
                      "input is " + std::to_string(n_) + " bytes, limit is " + std::to_string(opt_.limits.max_file_bytes),
                      name_);
  if (n_ < kBlock) return fail(ErrorCode::Parse, "header", "not a C3D file: shorter than its 512-byte header");
  if (b_[1] != 0x50)
    return fail(ErrorCode::Parse, "header byte 2",
                "not a C3D file: expected the key 0x50, found 0x" + [&] {
                  const char* hex = "0123456789abcdef";
                  return std::string{hex[b_[1] >> 4], hex[b_[1] & 15]};
                }());
  const std::size_t param_block = b_[0];
  if (param_block < 2) return fail(ErrorCode::Format, "header byte 1", "parameter section block must be 2 or more, found " + std::to_string(param_block));
  const std::size_t pstart = (param_block - 1) * kBlock;
  if (pstart + 4 > n_) return fail(ErrorCode::Parse, "header byte 1", "the parameter section starts past the end of the file");
  const int processor = b_[pstart + 3];
  if (processor == 85 || processor == 86)
    return fail(ErrorCode::Unsupported, "parameter section byte 4",
                std::string(processor == 85 ? "DEC (VAX)" : "SGI/MIPS (big-endian)") +
                    " C3D files are not supported; only Intel (processor type 84) files are. Convert the file "
                    "with the capture software or a C3D tool (e.g. ezc3d, btk) to Intel format");
  if (processor != 84)
    return fail(ErrorCode::Format, "parameter section byte 4",
                "unknown processor type " + std::to_string(processor) + " (expected 84 Intel, 85 DEC or 86 MIPS)");
  KEYRIG_TRY_STATUS(parse_parameters(pstart));

  C3dClip out;
  // Point count.
  std::size_t points = u16(2);
  if (auto used = number("POINT:USED", true)) {
    if (static_cast<std::size_t>(*used) != points)
      return fail(ErrorCode::Format, "parameter POINT:USED",
                  "POINT:USED is " + std::to_string(static_cast<std::size_t>(*used)) + " but the header says " +
                      std::to_string(points) + " points");
  }
  if (points == 0) return fail(ErrorCode::Format, "header word 2", "the file has no 3D points");
  if (points > static_cast<std::size_t>(opt_.limits.max_points))
    return fail(ErrorCode::Limit, "header word 2",
                std::to_string(points) + " points, limit is " + std::to_string(opt_.limits.max_points));
  // Frame count.
  out.first_frame = u16(6);
  const long header_frames = static_cast<long>(u16(8)) - static_cast<long>(u16(6)) + 1;
  double frames_d = static_cast<double>(header_frames);
  std::string frames_where = "header words 4-5";
  if (auto pf = number("POINT:FRAMES", true)) {
    frames_d = *pf;
    frames_where = "parameter POINT:FRAMES";
    const Param* s = find("TRIAL:ACTUAL_START_FIELD");
    const Param* e = find("TRIAL:ACTUAL_END_FIELD");
    if (*pf == 65535.0 && s && e && s->type == 2 && e->type == 2 && s->count >= 2 && e->count >= 2) {
      const double start = u16(s->offset) + 65536.0 * u16(s->offset + 2);
      const double stop = u16(e->offset) + 65536.0 * u16(e->offset + 2);
      frames_d = stop - start + 1;
      frames_where = "parameter TRIAL:ACTUAL_END_FIELD";
    }
  }
  if (!std::isfinite(frames_d) || frames_d < 1 || frames_d != std::floor(frames_d))
    return fail(ErrorCode::Format, frames_where, "the file declares no frames (or a non-integer count)");
  if (frames_d > static_cast<double>(opt_.limits.max_frames))
    return fail(ErrorCode::Limit, frames_where,
                "the file declares " + std::to_string(static_cast<long long>(frames_d)) + " frames, limit is " +
                    std::to_string(opt_.limits.max_frames));
  const auto frames_declared = static_cast<std::size_t>(frames_d);
  out.frames_declared = static_cast<int>(frames_declared);
  // Scale: negative means float data.
  double scale = f32(12);
  if (auto ps = number("POINT:SCALE")) scale = *ps;
  if (!std::isfinite(scale) || scale == 0.0)
    return fail(ErrorCode::Format, "parameter POINT:SCALE", "POINT:SCALE must be a non-zero finite number");
  out.scale = scale;
  out.float_data = scale < 0.0;
  // Rate.
  double rate = f32(20);
  if (auto pr = number("POINT:RATE")) rate = *pr;
  if (!std::isfinite(rate) || !(rate > 0.0))
    return fail(ErrorCode::Format, "parameter POINT:RATE", "the point rate must be a positive number, found " + std::to_string(rate));
  // Data start (1-based block).
  std::size_t data_block = u16(16);
  if (auto pd = number("POINT:DATA_START", true)) data_block = static_cast<std::size_t>(*pd);
  if (data_block < 2) return fail(ErrorCode::Format, "parameter POINT:DATA_START", "data start block must be 2 or more");
  const std::size_t data_off = (data_block - 1) * kBlock;
  out.analog_words_per_frame = u16(4);
  // Units.
  out.units = "mm";
  for (const auto& u : strings("POINT:UNITS"))
    if (!u.empty()) {
      out.units = u;
      break;
    }
  {
    std::string u;
    for (char c : out.units) u.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    if (u == "mm" || u == "millimeters" || u == "millimetres") out.metres_per_unit = 0.001;
    else if (u == "cm" || u == "centimeters" || u == "centimetres") out.metres_per_unit = 0.01;
    else if (u == "m" || u == "meters" || u == "metres") out.metres_per_unit = 1.0;
    else
      return fail(ErrorCode::Unsupported, "parameter POINT:UNITS",
                  "unknown point units \"" + out.units + "\" (expected mm, cm or m)");
  }
  // Labels: LABELS, then LABELS2, LABELS3 … until every point has one.
  std::vector<std::string> labels = strings("POINT:LABELS");
  for (int k = 2; labels.size() < points && k < 1000; ++k) {
    const std::string key = "POINT:LABELS" + std::to_string(k);
    if (!find(key)) break;
    auto more = strings(key);
    labels.insert(labels.end(), more.begin(), more.end());
  }
  labels.resize(points);
  std::set<std::string> seen;
  for (std::size_t i = 0; i < points; ++i) {
    std::string base = labels[i].empty() ? "point" + std::to_string(i + 1) : labels[i];
    std::string name = base;
    for (int k = 2; seen.count(name); ++k) name = base + "_" + std::to_string(k);
    seen.insert(name);
    labels[i] = name;
  }

  // Point data: per frame, points × (x, y, z, residual/mask), then the analog samples.
  const std::size_t elem = out.float_data ? 4 : 2;
  const std::size_t frame_words = points * 4 + static_cast<std::size_t>(out.analog_words_per_frame);
  const std::size_t frame_bytes = frame_words * elem;
  const std::size_t available = data_off >= n_ ? 0 : (n_ - data_off) / frame_bytes;
  std::size_t frames = frames_declared;
  if (available < frames_declared) {
    if (!opt_.allow_truncated || available == 0)
      return fail(ErrorCode::Parse, "data section",
                  "the file is cut short: it declares " + std::to_string(frames_declared) + " frames (" +
                      frames_where + ") of " + std::to_string(frame_bytes) + " bytes from byte " +
                      std::to_string(data_off) + ", but holds " + std::to_string(available) + " complete frames");
    frames = available;
  }
  keypoints::KeypointClip& clip = out.clip;
  clip.layout = "custom";
  clip.names = std::move(labels);
  clip.fps = rate;
  clip.source = name_;
  clip.times_s.resize(frames);
  clip.positions.assign(frames * points, math::Vec3::Zero());
  clip.confidence.assign(frames * points, 0.0f);
  const bool z_up = opt_.up == "+z";
  const double int_scale = std::abs(scale);
  for (std::size_t f = 0; f < frames; ++f) {
    clip.times_s[f] = static_cast<double>(f) / rate;
    const std::size_t base = data_off + f * frame_bytes;
    for (std::size_t p = 0; p < points; ++p) {
      const std::size_t at = base + p * 4 * elem;
      double v[3];
      bool seen_point;
      if (out.float_data) {
        for (std::size_t k = 0; k < 3; ++k) v[k] = f32(at + 4 * k);
        const float w = f32(at + 12);
        seen_point = !(w < 0.0f) && !std::isnan(w);
      } else {
        for (std::size_t k = 0; k < 3; ++k) v[k] = i16(at + 2 * k) * int_scale;
        seen_point = i16(at + 6) >= 0;
      }
      if (!seen_point) continue;
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
        return fail(ErrorCode::Format,
                    "frame " + std::to_string(f) + ", point " + std::to_string(p) + " (" + clip.names[p] + ")",
                    "non-finite coordinate in a point marked as seen");
      clip.positions[f * points + p] =
          keypoints_detail::to_keyrig_axes(v[0], v[1], v[2], out.metres_per_unit, z_up);
      clip.confidence[f * points + p] = 1.0f;
    }
  }
  return out;
}

}  // namespace

Result<C3dClip> read_c3d_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                     const C3dReadOptions& options) {
  const std::string n = name.empty() ? std::string("<memory>") : name;
  try {
    return Reader(bytes, n, options).read();
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::Limit, "out of memory while reading the C3D file", n);
  }
}

Result<C3dClip> read_c3d(const std::string& path, const C3dReadOptions& options) {
  auto bytes = read_file(path, options.limits.max_file_bytes);
  if (!bytes) return bytes.error();
  return read_c3d_from_memory(*bytes, path, options);
}

}  // namespace keyrig::io
