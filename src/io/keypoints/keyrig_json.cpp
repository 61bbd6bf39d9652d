// keyrig keypoints JSON (format 1): reader and writer. docs/formats.md, "Keypoint files".
#include <cassert>
#include <cmath>
#include <optional>
#include <set>

#include "keypoints_detail.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/keypoints/layouts.hpp"

namespace keyrig::io::keypoints_detail {

namespace {

using keypoints::KeypointClip;

// Points of the layout when it is named, or nullopt for "custom" / unknown ids.
std::optional<std::vector<std::string>> named_layout_names(const std::string& id) {
  const auto layout = keypoints::layout_from_id(id);
  if (!layout || *layout == keypoints::Layout::Custom) return std::nullopt;
  return keypoints::layout_name_strings(*layout);
}

std::string known_layouts() {
  return "\"mediapipe33\", \"h36m17\", \"coco17\", \"body25\" or \"custom\"";
}

}  // namespace

namespace {

// Everything above "frames": format, version, layout, names, fps, units, up.
struct KeyrigHeader {
  KeypointClip clip;  // layout, names, fps, source
  double scale = 1.0;
  bool z_up = false;
};

Result<KeyrigHeader> read_keyrig_header(const Json& doc, const std::string& name,
                                        const KeypointReadOptions& options) {
  const auto at = [&](const std::string& pointer) { return json_where(name, pointer); };
  if (!doc.is_object())
    return make_error(ErrorCode::Format,
                      "expected a keyrig keypoints object at the top level, found " + describe(doc),
                      at(""));

  // format, version
  const auto fmt = doc.find("format");
  if (fmt == doc.end())
    return make_error(ErrorCode::Format, "missing member \"format\" (expected \"keyrig.keypoints\")",
                      at("/format"));
  if (!fmt->is_string() || fmt->get_ref<const std::string&>() != "keyrig.keypoints")
    return make_error(ErrorCode::Format,
                      "expected \"format\": \"keyrig.keypoints\", found " + describe(*fmt),
                      at("/format"));
  const auto ver = doc.find("version");
  if (ver == doc.end())
    return make_error(ErrorCode::Format, "missing member \"version\" (expected 1)", at("/version"));
  if (!ver->is_number_integer() && !ver->is_number_unsigned())
    return make_error(ErrorCode::Format, "expected \"version\": 1, found " + describe(*ver),
                      at("/version"));
  if (ver->get<std::int64_t>() != 1)
    return make_error(ErrorCode::Unsupported,
                      "unsupported keyrig keypoints version: expected 1, found " + ver->dump(),
                      at("/version"));

  KeypointClip clip;
  clip.source = name;

  // layout, names
  const auto lay = doc.find("layout");
  if (lay == doc.end())
    return make_error(ErrorCode::Format, "missing member \"layout\" (expected " + known_layouts() + ")",
                      at("/layout"));
  if (!lay->is_string() || !keypoints::layout_from_id(lay->get_ref<const std::string&>()))
    return make_error(ErrorCode::Format,
                      "unknown layout: expected " + known_layouts() + ", found " + describe(*lay),
                      at("/layout"));
  clip.layout = lay->get<std::string>();
  const std::optional<std::vector<std::string>> layout_names = named_layout_names(clip.layout);

  const auto names = doc.find("names");
  if (names == doc.end()) {
    if (!layout_names)
      return make_error(ErrorCode::Format, "layout \"custom\" needs a \"names\" array", at("/names"));
    clip.names = *layout_names;
  } else {
    if (!names->is_array())
      return make_error(ErrorCode::Format, "expected \"names\" to be an array of strings, found " +
                                               describe(*names),
                        at("/names"));
    if (names->size() > static_cast<std::size_t>(std::max(options.limits.max_points, 0)))
      return make_error(ErrorCode::Limit,
                        "names has " + std::to_string(names->size()) +
                            " points, limit is " + std::to_string(options.limits.max_points),
                        at("/names"));
    if (layout_names && names->size() != layout_names->size())
      return make_error(ErrorCode::Format,
                        "layout \"" + clip.layout + "\" has " + std::to_string(layout_names->size()) +
                            " points, but \"names\" has " + std::to_string(names->size()),
                        at("/names"));
    std::set<std::string> seen;
    for (std::size_t i = 0; i < names->size(); ++i) {
      const Json& n = (*names)[i];
      const std::string ptr = pointer_join("/names", i);
      if (!n.is_string() || n.get_ref<const std::string&>().empty())
        return make_error(ErrorCode::Format, "expected a non-empty point name, found " + describe(n),
                          at(ptr));
      const std::string& s = n.get_ref<const std::string&>();
      if (layout_names && s != (*layout_names)[i])
        return make_error(ErrorCode::Format,
                          "layout \"" + clip.layout + "\" expects point " + std::to_string(i) +
                              " to be \"" + (*layout_names)[i] + "\", found \"" + s + "\"",
                          at(ptr));
      if (!seen.insert(s).second)
        return make_error(ErrorCode::Format, "duplicate point name \"" + s + "\"", at(ptr));
      clip.names.push_back(s);
    }
  }
  if (clip.names.empty())
    return make_error(ErrorCode::Format, "expected at least one point name, found none", at("/names"));
  if (clip.point_count() > options.limits.max_points)
    return make_error(ErrorCode::Limit,
                      "clip has " + std::to_string(clip.point_count()) + " points, limit is " +
                          std::to_string(options.limits.max_points),
                      at("/layout"));

  // fps: required unless the caller overrides it.
  const auto fps = doc.find("fps");
  if (fps == doc.end()) {
    if (!options.fps)
      return make_error(ErrorCode::Format, "missing member \"fps\" (expected a positive number)",
                        at("/fps"));
  } else {
    if (!fps->is_number() || !(fps->get<double>() > 0.0))
      return make_error(ErrorCode::Format, "expected \"fps\" to be a positive number, found " +
                                               describe(*fps),
                        at("/fps"));
    clip.fps = fps->get<double>();
  }

  // units, up
  double scale = 1.0;
  if (const auto units = doc.find("units"); units != doc.end()) {
    if (units->is_string()) {
      const std::string& u = units->get_ref<const std::string&>();
      if (u == "m") scale = 1.0;
      else if (u == "cm") scale = 0.01;
      else if (u == "mm") scale = 0.001;
      else
        return make_error(ErrorCode::Format,
                          "unknown units: expected \"m\", \"cm\", \"mm\" or metres per unit as a "
                          "positive number, found " + describe(*units),
                          at("/units"));
    } else if (units->is_number() && units->get<double>() > 0.0) {
      scale = units->get<double>();
    } else {
      return make_error(ErrorCode::Format,
                        "unknown units: expected \"m\", \"cm\", \"mm\" or metres per unit as a "
                        "positive number, found " + describe(*units),
                        at("/units"));
    }
  }
  bool z_up = false;
  if (const auto up = doc.find("up"); up != doc.end()) {
    if (up->is_string() && up->get_ref<const std::string&>() == "+y") z_up = false;
    else if (up->is_string() && up->get_ref<const std::string&>() == "+z") z_up = true;
    else
      return make_error(ErrorCode::Format,
                        "unknown up axis: expected \"+y\" or \"+z\", found " + describe(*up),
                        at("/up"));
  }

  return KeyrigHeader{std::move(clip), scale, z_up};
}

}  // namespace

Result<KeypointClip> read_keyrig_json(const Json& doc, const std::string& name,
                                      const KeypointReadOptions& options) {
  const auto at = [&](const std::string& pointer) { return json_where(name, pointer); };
  Result<KeyrigHeader> header = read_keyrig_header(doc, name, options);
  if (!header) return header.error();
  KeypointClip clip = std::move(header->clip);
  const double scale = header->scale;
  const bool z_up = header->z_up;
  // frames
  const auto frames = doc.find("frames");
  if (frames == doc.end())
    return make_error(ErrorCode::Format, "missing member \"frames\" (expected an array)", at("/frames"));
  if (!frames->is_array())
    return make_error(ErrorCode::Format, "expected \"frames\" to be an array, found " + describe(*frames),
                      at("/frames"));
  if (frames->empty())
    return make_error(ErrorCode::Format, "expected at least one frame, found 0", at("/frames"));
  if (static_cast<std::int64_t>(frames->size()) > options.limits.max_frames)
    return make_error(ErrorCode::Limit,
                      "clip has " + std::to_string(frames->size()) + " frames, limit is " +
                          std::to_string(options.limits.max_frames),
                      at("/frames"));

  const std::size_t point_count = clip.names.size();
  bool first_has_t = false;
  for (std::size_t f = 0; f < frames->size(); ++f) {
    const Json& frame = (*frames)[f];
    const std::string fptr = pointer_join("/frames", f);
    if (!frame.is_object())
      return make_error(ErrorCode::Format, "expected a frame object, found " + describe(frame),
                        at(fptr));
    // Time: either every frame has "t" or none does (then t = frame / fps).
    const auto t = frame.find("t");
    const bool has_t = t != frame.end();
    if (f == 0) first_has_t = has_t;
    if (has_t != first_has_t)
      return make_error(ErrorCode::Format,
                        std::string("expected every frame to ") + (first_has_t ? "have" : "omit") +
                            " \"t\" like frame 0, but this one " + (has_t ? "has it" : "does not"),
                        at(pointer_join(fptr, "t")));
    double time = static_cast<double>(f) / clip.fps;
    if (has_t) {
      if (!t->is_number())
        return make_error(ErrorCode::Format, "expected \"t\" in seconds, found " + describe(*t),
                          at(pointer_join(fptr, "t")));
      time = t->get<double>();
    }
    if (!clip.times_s.empty() && !(time > clip.times_s.back()))
      return make_error(ErrorCode::Format,
                        "times must increase: expected t greater than " +
                            Json(clip.times_s.back()).dump() + " (frame " + std::to_string(f - 1) +
                            "), found " + Json(time).dump(),
                        at(pointer_join(fptr, "t")));

    const auto pts = frame.find("points");
    if (pts == frame.end())
      return make_error(ErrorCode::Format, "missing member \"points\" in frame",
                        at(pointer_join(fptr, "points")));
    const std::string pptr = pointer_join(fptr, "points");
    if (!pts->is_array())
      return make_error(ErrorCode::Format, "expected \"points\" to be an array, found " + describe(*pts),
                        at(pptr));
    if (pts->size() != point_count)
      return make_error(ErrorCode::Format,
                        "expected " + std::to_string(point_count) + " points (layout \"" +
                            clip.layout + "\"), found " + std::to_string(pts->size()),
                        at(pptr));
    for (std::size_t i = 0; i < point_count; ++i) {
      const Json& p = (*pts)[i];
      const std::string ptr = pointer_join(pptr, i);
      if (p.is_null()) {
        clip.positions.emplace_back(0.0, 0.0, 0.0);
        clip.confidence.push_back(0.0f);
        continue;
      }
      if (!p.is_array() || (p.size() != 3 && p.size() != 4))
        return make_error(ErrorCode::Format,
                          "expected a point [x, y, z], [x, y, z, confidence] or null, found " +
                              describe(p),
                          at(ptr));
      double c[4] = {0.0, 0.0, 0.0, 1.0};
      for (std::size_t k = 0; k < p.size(); ++k) {
        if (!p[k].is_number())
          return make_error(ErrorCode::Format,
                            std::string("expected a finite number for ") +
                                (k == 3 ? "confidence" : "a coordinate") + ", found " + describe(p[k]),
                            at(pointer_join(ptr, k)));
        c[k] = p[k].get<double>();
      }
      if (!(c[3] >= 0.0 && c[3] <= 1.0))
        return make_error(ErrorCode::Format,
                          "expected confidence in [0, 1], found " + Json(c[3]).dump(),
                          at(pointer_join(ptr, 3)));
      const math::Vec3 v = to_keyrig_axes(c[0], c[1], c[2], scale, z_up);
      if (!v.allFinite())
        return make_error(ErrorCode::Format,
                          "point overflows to infinity after unit conversion (scale " +
                              Json(scale).dump() + ")",
                          at(ptr));
      clip.positions.push_back(v);
      clip.confidence.push_back(static_cast<float>(c[3]));
    }
    clip.times_s.push_back(time);
  }
  return clip;
}

namespace {

namespace dom = simdjson::dom;

// A (small) simdjson value as nlohmann Json, for the header members; nullopt past `max_depth`
// (the general reader's limit, counted the same way) or on a number simdjson cannot hold.
std::optional<Json> to_nlohmann(dom::element e, int depth, int max_depth) {
  if (depth > max_depth) return std::nullopt;
  switch (e.type()) {
    case dom::element_type::NULL_VALUE: return Json(nullptr);
    case dom::element_type::BOOL: return Json(bool(e.get_bool().value_unsafe()));
    case dom::element_type::INT64: return Json(e.get_int64().value_unsafe());
    case dom::element_type::UINT64: return Json(e.get_uint64().value_unsafe());
    case dom::element_type::DOUBLE: return Json(e.get_double().value_unsafe());
    case dom::element_type::STRING: return Json(std::string(e.get_string().value_unsafe()));
    case dom::element_type::ARRAY: {
      Json a = Json::array();
      for (dom::element v : dom::array(e)) {
        std::optional<Json> j = to_nlohmann(v, depth + 1, max_depth);
        if (!j) return std::nullopt;
        a.push_back(std::move(*j));
      }
      return a;
    }
    case dom::element_type::OBJECT: {
      Json o = Json::object();
      for (dom::key_value_pair kv : dom::object(e)) {
        std::optional<Json> j = to_nlohmann(kv.value, depth + 1, max_depth);
        if (!j) return std::nullopt;
        o[std::string(kv.key)] = std::move(*j);  // duplicate keys: the last wins, as in nlohmann's DOM
      }
      return o;
    }
  }
  return std::nullopt;
}

std::optional<KeypointClip> keyrig_fast(dom::element doc, const std::string& name,
                                        const KeypointReadOptions& options) {
  // A frame's point arrays sit at depth 5 (object, frames, frame, points, point); one level of
  // margin, which also lets tests force the general reader with a limit of exactly 5.
  if (options.limits.max_json_depth < 6) return std::nullopt;
  dom::object top;
  if (doc.get_object().get(top) != simdjson::SUCCESS) return std::nullopt;
  Json head = Json::object();
  std::optional<dom::element> frames_el;
  for (dom::key_value_pair kv : top) {
    if (kv.key == "frames") {
      frames_el = kv.value;
      continue;
    }
    std::optional<Json> j = to_nlohmann(kv.value, 2, options.limits.max_json_depth);
    if (!j) return std::nullopt;
    head[std::string(kv.key)] = std::move(*j);
  }
  Result<KeyrigHeader> header = read_keyrig_header(head, name, options);
  if (!header || !frames_el) return std::nullopt;
  KeypointClip clip = std::move(header->clip);
  const double scale = header->scale;
  const bool z_up = header->z_up;
  dom::array frames;
  if (frames_el->get_array().get(frames) != simdjson::SUCCESS || frames.size() == 0 ||
      static_cast<std::int64_t>(frames.size()) > options.limits.max_frames)
    return std::nullopt;
  const std::size_t point_count = clip.names.size();
  clip.times_s.reserve(frames.size());
  clip.positions.reserve(frames.size() * point_count);
  clip.confidence.reserve(frames.size() * point_count);
  bool first_has_t = false;
  std::size_t f = 0;
  for (dom::element frame : frames) {
    dom::object fo;
    if (frame.get_object().get(fo) != simdjson::SUCCESS) return std::nullopt;
    std::optional<dom::element> t_el, pts_el;
    for (dom::key_value_pair kv : fo) {
      if (kv.key == "t") t_el = kv.value;
      else if (kv.key == "points") pts_el = kv.value;
    }
    if (f == 0) first_has_t = t_el.has_value();
    if (t_el.has_value() != first_has_t || !pts_el) return std::nullopt;
    double time = static_cast<double>(f) / clip.fps;
    if (t_el && t_el->get_double().get(time) != simdjson::SUCCESS) return std::nullopt;
    if (!clip.times_s.empty() && !(time > clip.times_s.back())) return std::nullopt;
    dom::array pts;
    if (pts_el->get_array().get(pts) != simdjson::SUCCESS || pts.size() != point_count) return std::nullopt;
    for (dom::element p : pts) {
      if (p.is_null()) {
        clip.positions.emplace_back(0.0, 0.0, 0.0);
        clip.confidence.push_back(0.0f);
        continue;
      }
      dom::array pa;
      if (p.get_array().get(pa) != simdjson::SUCCESS) return std::nullopt;
      double c[4] = {0.0, 0.0, 0.0, 1.0};
      std::size_t k = 0;
      for (dom::element v : pa) {
        if (k == 4 || v.get_double().get(c[k]) != simdjson::SUCCESS) return std::nullopt;
        ++k;
      }
      if (k != 3 && k != 4) return std::nullopt;
      if (!(c[3] >= 0.0 && c[3] <= 1.0)) return std::nullopt;
      const math::Vec3 v = to_keyrig_axes(c[0], c[1], c[2], scale, z_up);
      if (!v.allFinite()) return std::nullopt;
      clip.positions.push_back(v);
      clip.confidence.push_back(static_cast<float>(c[3]));
    }
    clip.times_s.push_back(time);
    ++f;
  }
  return clip;
}

}  // namespace

std::optional<KeypointClip> keyrig_fast_from_dom(simdjson::dom::element doc, const std::string& name,
                                                 const KeypointReadOptions& options) {
  try {
    return keyrig_fast(doc, name, options);
  } catch (const std::exception&) {
    return std::nullopt;  // the general reader decides
  }
}

}  // namespace keyrig::io::keypoints_detail

namespace keyrig::io {

std::string keypoints_to_json(const keypoints::KeypointClip& clip) {
  using keypoints_detail::Json;
  const std::size_t n = clip.names.size();
  assert(clip.positions.size() == clip.times_s.size() * n);
  assert(clip.confidence.size() == clip.positions.size());

  // The layout is written only when the names are exactly that layout's; otherwise "custom".
  std::string layout = "custom";
  if (const auto l = keypoints::layout_from_id(clip.layout);
      l && *l != keypoints::Layout::Custom && keypoints::layout_name_strings(*l) == clip.names)
    layout = clip.layout;

  nlohmann::ordered_json head;
  head["format"] = "keyrig.keypoints";
  head["version"] = 1;
  head["layout"] = layout;
  head["names"] = clip.names;
  head["fps"] = clip.fps;
  head["units"] = "m";
  head["up"] = "+y";

  // Header members on one line, then one frame per line: diff-friendly and still valid JSON.
  std::string out = head.dump();
  out.pop_back();  // the closing '}'
  out += ",\"frames\":[\n";
  for (std::size_t f = 0; f < clip.times_s.size(); ++f) {
    Json points = Json::array();
    for (std::size_t i = 0; i < n; ++i) {
      const math::Vec3& p = clip.positions[f * n + i];
      const float c = clip.confidence[f * n + i];
      assert(p.allFinite() && c >= 0.0f && c <= 1.0f);
      if (c == 0.0f && p.isZero(0.0)) {
        points.push_back(nullptr);  // a missing point
      } else {
        points.push_back(Json::array({p.x(), p.y(), p.z(), static_cast<double>(c)}));
      }
    }
    nlohmann::ordered_json frame;
    frame["t"] = clip.times_s[f];
    frame["points"] = std::move(points);
    out += frame.dump();
    out += f + 1 < clip.times_s.size() ? ",\n" : "\n";
  }
  out += "]}\n";
  return out;
}

Status write_keypoints_json(const keypoints::KeypointClip& clip, const std::string& path) {
  const std::size_t n = clip.names.size();
  if (clip.positions.size() != clip.times_s.size() * n || clip.confidence.size() != clip.positions.size())
    return make_error(ErrorCode::InvalidArgument,
                      "clip arrays disagree: expected " + std::to_string(clip.times_s.size() * n) +
                          " positions and confidences, found " + std::to_string(clip.positions.size()) +
                          " and " + std::to_string(clip.confidence.size()),
                      path);
  for (std::size_t k = 0; k < clip.positions.size(); ++k) {
    if (!clip.positions[k].allFinite() || !(clip.confidence[k] >= 0.0f && clip.confidence[k] <= 1.0f))
      return make_error(ErrorCode::InvalidArgument,
                        "clip has a non-finite position or a confidence outside [0, 1] at frame " +
                            std::to_string(k / std::max<std::size_t>(n, 1)) + ", point " +
                            std::to_string(k % std::max<std::size_t>(n, 1)),
                        path);
  }
  for (std::size_t f = 0; f < clip.times_s.size(); ++f) {
    if (!std::isfinite(clip.times_s[f]) || (f > 0 && !(clip.times_s[f] > clip.times_s[f - 1])))
      return make_error(ErrorCode::InvalidArgument,
                        "clip times must be finite and increasing, frame " + std::to_string(f) +
                            " is not",
                        path);
  }
  if (!(clip.fps > 0.0) || !std::isfinite(clip.fps))
    return make_error(ErrorCode::InvalidArgument, "clip fps must be positive", path);
  try {
    return write_file_atomic(path, keypoints_to_json(clip));
  } catch (const std::exception& e) {
    return make_error(ErrorCode::Io, std::string("cannot serialise clip: ") + e.what(), path);
  }
}

}  // namespace keyrig::io
