// MediaPipe Pose world landmarks (JSON document or JSON Lines). docs/formats.md, "Keypoint files".
//
// MediaPipe's world landmarks are metres with the origin between the hips, x to the image's
// right, y down, z away from the camera. (x, y, z) → (x, −y, −z) is a rotation of 180° about X
// (determinant +1), so handedness is kept: a subject facing the camera has its own left at
// MediaPipe +x and, after the rotation, faces +Z with its left at +X and its head at +Y.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <simdjson.h>

#include "keypoints_detail.hpp"
#include "keyrig/keypoints/frame_rate.hpp"
#include "keyrig/keypoints/layouts.hpp"

namespace keyrig::io::keypoints_detail {

namespace {

using keypoints::KeypointClip;

constexpr std::size_t kLandmarks = 33;
constexpr double kDefaultFps = 30.0;
constexpr float kFloorConfidence = 0.5f;

// Collects frames in source units before the clip-wide floor shift.
struct Builder {
  KeypointClip clip;
  std::vector<bool> detected;        // per frame: false for an empty / null frame
  std::optional<bool> has_time;      // fixed by the first frame
  std::int64_t max_frames = 0;
  bool image = false;                // image landmarks (normalized, as read) instead of world ones
};

// A frame object's world landmarks: the MediaPipe APIs' names first, then keyrig's "landmarks".
constexpr const char* kWorldKeys[] = {"worldLandmarks", "world_landmarks", "pose_world_landmarks"};
constexpr const char* kImageKeys[] = {"image_landmarks", "pose_landmarks"};

// The landmark array of a frame object that `b` reads, or an error naming the keys looked for.
Result<std::pair<const Json*, std::string>> frame_landmarks(const Json& frame, const std::string& ptr,
                                                            const WhereFn& at, const Builder& b) {
  const Json* world = nullptr;
  const char* world_key = nullptr;
  for (const char* k : kWorldKeys)
    if (const auto it = frame.find(k); it != frame.end()) {
      world = &*it;
      world_key = k;
      break;
    }
  const auto plain = frame.find("landmarks");
  if (!b.image) {
    if (world) return std::make_pair(world, pointer_join(ptr, world_key));
    if (plain != frame.end()) return std::make_pair(&*plain, pointer_join(ptr, "landmarks"));
    return make_error(ErrorCode::Format,
                      "expected a frame object to have \"worldLandmarks\" or \"landmarks\" (an array of 33 landmarks)",
                      at(pointer_join(ptr, "landmarks")));
  }
  for (const char* k : kImageKeys)
    if (const auto it = frame.find(k); it != frame.end()) return std::make_pair(&*it, pointer_join(ptr, k));
  // MediaPipe Tasks' PoseLandmarkerResult: "landmarks" are the image ones next to "worldLandmarks".
  if (world && plain != frame.end()) return std::make_pair(&*plain, pointer_join(ptr, "landmarks"));
  return make_error(ErrorCode::Format,
                    "expected a frame object with image landmarks: \"image_landmarks\", \"pose_landmarks\", or "
                    "\"landmarks\" next to \"worldLandmarks\"",
                    at(ptr));
}

// Reads one frame: an array of 33 landmarks, [] / null (no pose detected: every point missing),
// or {"t": s | "timestamp_ms": ms, "landmarks": [...]}.
Status read_frame(const Json& frame, const std::string& ptr, const WhereFn& at, Builder& b) {
  if (static_cast<std::int64_t>(b.clip.times_s.size()) >= b.max_frames)
    return make_error(ErrorCode::Limit,
                      "more than " + std::to_string(b.max_frames) + " frames (the limit)", at(ptr));
  const std::size_t f = b.clip.times_s.size();
  const Json* landmarks = &frame;
  std::string lptr = ptr;
  std::optional<double> time;
  if (frame.is_object()) {
    auto lm = frame_landmarks(frame, ptr, at, b);
    if (!lm) return lm.error();
    landmarks = lm->first;
    lptr = lm->second;
    if (const auto t = frame.find("t"); t != frame.end()) {
      if (!t->is_number())
        return make_error(ErrorCode::Format, "expected \"t\" in seconds, found " + describe(*t),
                          at(pointer_join(ptr, "t")));
      time = t->get<double>();
    } else if (const auto ms = frame.find("timestamp_ms"); ms != frame.end()) {
      if (!ms->is_number())
        return make_error(ErrorCode::Format,
                          "expected \"timestamp_ms\" in milliseconds, found " + describe(*ms),
                          at(pointer_join(ptr, "timestamp_ms")));
      time = ms->get<double>() / 1000.0;
    }
  } else if (b.image && !frame.is_null()) {
    return make_error(ErrorCode::Format,
                      "expected a frame object with image landmarks; a bare array of landmarks is world landmarks",
                      at(ptr));
  }
  if (!b.has_time) b.has_time = time.has_value();
  if (*b.has_time != time.has_value())
    return make_error(ErrorCode::Format,
                      std::string("expected every frame to ") + (*b.has_time ? "have" : "omit") +
                          " a time (\"t\" or \"timestamp_ms\") like the first frame",
                      at(ptr));
  const double t = time ? *time : static_cast<double>(f) / b.clip.fps;
  if (!b.clip.times_s.empty() && !(t > b.clip.times_s.back()))
    return make_error(ErrorCode::Format,
                      "times must increase: expected a time greater than " +
                          Json(b.clip.times_s.back()).dump() + " s (previous frame), found " +
                          Json(t).dump() + " s",
                      at(ptr));

  if (landmarks->is_null() || (landmarks->is_array() && landmarks->empty())) {
    for (std::size_t i = 0; i < kLandmarks; ++i) {
      b.clip.positions.emplace_back(0.0, 0.0, 0.0);
      b.clip.confidence.push_back(0.0f);
    }
    b.detected.push_back(false);
    b.clip.times_s.push_back(t);
    return Ok{};
  }
  if (!landmarks->is_array())
    return make_error(ErrorCode::Format,
                      "expected a frame: an array of 33 landmarks, found " + describe(*landmarks),
                      at(lptr));
  if (landmarks->size() != kLandmarks)
    return make_error(ErrorCode::Format,
                      "expected 33 landmarks in a MediaPipe Pose frame, found " +
                          std::to_string(landmarks->size()),
                      at(lptr));
  for (std::size_t i = 0; i < kLandmarks; ++i) {
    const Json& lm = (*landmarks)[i];
    const std::string ptr_i = pointer_join(lptr, i);
    if (!lm.is_object())
      return make_error(ErrorCode::Format,
                        "expected a landmark {\"x\", \"y\", \"z\", \"visibility\"}, found " +
                            describe(lm),
                        at(ptr_i));
    double xyz[3] = {0.0, 0.0, 0.0};
    const char* const axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      const auto v = lm.find(axes[k]);
      if (v == lm.end())
        return make_error(ErrorCode::Format, std::string("landmark is missing \"") + axes[k] + "\"",
                          at(pointer_join(ptr_i, axes[k])));
      if (!v->is_number())
        return make_error(ErrorCode::Format,
                          std::string("expected a finite number for \"") + axes[k] + "\", found " +
                              describe(*v),
                          at(pointer_join(ptr_i, axes[k])));
      xyz[k] = v->get<double>();
    }
    double conf = 1.0;
    for (const char* key : {"visibility", "presence"}) {
      const auto v = lm.find(key);
      if (v == lm.end()) continue;
      if (!v->is_number())
        return make_error(ErrorCode::Format,
                          std::string("expected a number for \"") + key + "\", found " + describe(*v),
                          at(pointer_join(ptr_i, key)));
      conf *= v->get<double>();
    }
    if (!std::isfinite(conf)) conf = 0.0;  // e.g. 1e300 * 1e300; clamped like any other value
    if (b.image) {
      b.clip.positions.emplace_back(xyz[0], xyz[1], xyz[2]);  // normalized image x, y; z as read
    } else {
      b.clip.positions.emplace_back(xyz[0], -xyz[1], -xyz[2]);
    }
    b.clip.confidence.push_back(static_cast<float>(std::clamp(conf, 0.0, 1.0)));
  }
  b.detected.push_back(true);
  b.clip.times_s.push_back(t);
  return Ok{};
}

// Fixes fps and shifts detected frames so that the lowest confident foot point is at y = 0.
Result<KeypointClip> finish(Builder b, const Json* fps_value, const WhereFn& at) {
  if (b.clip.times_s.empty())
    return make_error(ErrorCode::Format, "expected at least one frame, found 0", at(""));
  if (fps_value) {
    b.clip.fps = fps_value->get<double>();
  } else if (b.has_time && *b.has_time) {
    b.clip.fps = keypoints::sample_fps(b.clip.times_s, kDefaultFps);
  }
  if (b.image) return std::move(b.clip);  // image coordinates: no floor
  const std::vector<std::string>& names = b.clip.names;
  std::vector<std::size_t> feet;
  for (const char* n : {"left_ankle", "right_ankle", "left_heel", "right_heel", "left_foot_index",
                        "right_foot_index"})
    feet.push_back(static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin()));
  double floor = std::numeric_limits<double>::infinity();
  const std::size_t n = names.size();
  for (std::size_t f = 0; f < b.detected.size(); ++f) {
    if (!b.detected[f]) continue;
    for (std::size_t i : feet)
      if (b.clip.confidence[f * n + i] >= kFloorConfidence)
        floor = std::min(floor, b.clip.positions[f * n + i].y());
  }
  if (std::isfinite(floor)) {
    for (std::size_t f = 0; f < b.detected.size(); ++f) {
      if (!b.detected[f]) continue;
      for (std::size_t i = 0; i < n; ++i) b.clip.positions[f * n + i].y() -= floor;
    }
  }
  for (const math::Vec3& p : b.clip.positions)
    if (!p.allFinite())
      return make_error(ErrorCode::Format, "a landmark overflows to infinity after the floor shift",
                        at(""));
  return std::move(b.clip);
}

Builder make_builder(const std::string& name, const KeypointReadOptions& options) {
  Builder b;
  b.clip.layout = std::string(keypoints::layout_id(keypoints::Layout::MediaPipe33));
  b.clip.names = keypoints::layout_name_strings(keypoints::Layout::MediaPipe33);
  b.clip.source = name;
  b.clip.fps = kDefaultFps;
  b.max_frames = options.limits.max_frames;
  b.image = options.mediapipe_image_landmarks;
  return b;
}

Status check_point_limit(const std::string& name, const KeypointReadOptions& options) {
  if (static_cast<int>(kLandmarks) > options.limits.max_points)
    return make_error(ErrorCode::Limit,
                      "MediaPipe Pose has 33 points, limit is " +
                          std::to_string(options.limits.max_points),
                      name);
  return Ok{};
}

bool is_blank(std::string_view s) {
  return s.find_first_not_of(" \t\r\n") == std::string_view::npos;
}


enum class LandmarkKey { X, Y, Z, Visibility, Presence, Other };

// A landmark member's key, by length first: no string comparison for "x", "y", "z" (most of
// the keys of a document).
LandmarkKey landmark_key(std::string_view k) {
  switch (k.size()) {
    case 1:
      return k[0] == 'x' ? LandmarkKey::X : k[0] == 'y' ? LandmarkKey::Y : k[0] == 'z' ? LandmarkKey::Z : LandmarkKey::Other;
    case 8: return k == "presence" ? LandmarkKey::Presence : LandmarkKey::Other;
    case 10: return k == "visibility" ? LandmarkKey::Visibility : LandmarkKey::Other;
    default: return LandmarkKey::Other;
  }
}

// simdjson fast path for the common document shapes: {"fps": N, "frames": [...]} or a bare
// array of frames, each frame an array of 33 landmark objects (or [] / null). It fills the same
// Builder and runs the same finish() as the nlohmann path, and gives up (std::nullopt) on
// anything else or on any error, so that the nlohmann path reproduces the exact same Error and
// `where` for bad input. Duplicate keys keep the last value, like nlohmann's DOM.
std::optional<KeypointClip> fast_document(simdjson::dom::element doc, const std::string& name,
                                          const KeypointReadOptions& options) {
  namespace dom = simdjson::dom;
  if (static_cast<int>(kLandmarks) > options.limits.max_points || options.limits.max_json_depth < 4)
    return std::nullopt;
  Builder b = make_builder(name, options);
  dom::element frames_el;
  std::optional<double> fps;
  if (doc.is_object()) {
    bool have_frames = false;
    for (dom::key_value_pair kv : dom::object(doc)) {
      if (kv.key == "format") return std::nullopt;  // keyrig JSON (or a wrong "format"): not ours
      if (kv.key == "frames") {
        frames_el = kv.value;
        have_frames = true;
      } else if (kv.key == "fps") {
        double v = 0.0;
        if (kv.value.get_double().get(v) != simdjson::SUCCESS || !(v > 0.0)) return std::nullopt;
        fps = v;
      }
    }
    if (!have_frames) return std::nullopt;
  } else {
    frames_el = doc;
  }
  dom::array frames;
  if (frames_el.get_array().get(frames) != simdjson::SUCCESS) return std::nullopt;
  if (fps) b.clip.fps = *fps;
  if (frames.size() > static_cast<size_t>(std::max<std::int64_t>(b.max_frames, 0))) return std::nullopt;
  b.clip.times_s.reserve(frames.size());
  b.clip.positions.reserve(frames.size() * kLandmarks);
  b.clip.confidence.reserve(frames.size() * kLandmarks);
  b.detected.reserve(frames.size());
  b.has_time = false;
  for (dom::element frame : frames) {
    const double t = static_cast<double>(b.clip.times_s.size()) / b.clip.fps;
    if (!b.clip.times_s.empty() && !(t > b.clip.times_s.back())) return std::nullopt;
    dom::array lms;
    if (frame.is_null() || (frame.get_array().get(lms) == simdjson::SUCCESS && lms.size() == 0)) {
      for (std::size_t i = 0; i < kLandmarks; ++i) {
        b.clip.positions.emplace_back(0.0, 0.0, 0.0);
        b.clip.confidence.push_back(0.0f);
      }
      b.detected.push_back(false);
      b.clip.times_s.push_back(t);
      continue;
    }
    // Not an array of 33 (this includes a bare top-level array of landmarks, which the general
    // path reads as a single frame): the general path decides.
    if (!frame.is_array() || lms.size() != kLandmarks) return std::nullopt;
    for (dom::element lm : lms) {
      dom::object o;
      if (lm.get_object().get(o) != simdjson::SUCCESS) return std::nullopt;
      double xyz[3] = {0.0, 0.0, 0.0};
      bool seen[3] = {false, false, false};
      std::optional<double> visibility, presence;
      for (dom::key_value_pair kv : o) {
        const LandmarkKey key = landmark_key(kv.key);
        if (key == LandmarkKey::Other) continue;
        double v = 0.0;
        // get_double accepts exactly JSON numbers (integers included), like is_number().
        if (kv.value.get_double().get(v) != simdjson::SUCCESS) return std::nullopt;
        switch (key) {
          case LandmarkKey::X: xyz[0] = v; seen[0] = true; break;
          case LandmarkKey::Y: xyz[1] = v; seen[1] = true; break;
          case LandmarkKey::Z: xyz[2] = v; seen[2] = true; break;
          case LandmarkKey::Visibility: visibility = v; break;
          case LandmarkKey::Presence: presence = v; break;
          case LandmarkKey::Other: break;
        }
      }
      if (!seen[0] || !seen[1] || !seen[2]) return std::nullopt;
      double conf = 1.0;
      if (visibility) conf *= *visibility;
      if (presence) conf *= *presence;
      if (!std::isfinite(conf)) conf = 0.0;
      if (b.image) {
      b.clip.positions.emplace_back(xyz[0], xyz[1], xyz[2]);  // normalized image x, y; z as read
    } else {
      b.clip.positions.emplace_back(xyz[0], -xyz[1], -xyz[2]);
    }
      b.clip.confidence.push_back(static_cast<float>(std::clamp(conf, 0.0, 1.0)));
    }
    b.detected.push_back(true);
    b.clip.times_s.push_back(t);
  }
  const WhereFn at = [&name](const std::string& ptr) { return json_where(name, ptr); };
  const Json fps_json = fps ? Json(*fps) : Json();
  Result<KeypointClip> clip = finish(std::move(b), fps ? &fps_json : nullptr, at);
  if (!clip) return std::nullopt;
  return std::move(*clip);
}

}  // namespace

bool parse_fast(std::string_view text, simdjson::dom::element& doc) {
  // One parser per thread, kept: its buffers are reused instead of faulted in on every call.
  thread_local simdjson::dom::parser parser;
  return parser.parse(text.data(), text.size(), /*realloc_if_needed=*/true).get(doc) == simdjson::SUCCESS;
}

std::optional<KeypointClip> mediapipe_fast_from_dom(simdjson::dom::element doc, const std::string& name,
                                                    const KeypointReadOptions& options) {
  if (options.mediapipe_image_landmarks) return std::nullopt;  // frame objects: the general path
  try {
    return fast_document(doc, name, options);
  } catch (const std::exception&) {
    return std::nullopt;  // the general path reports (or succeeds) on its own terms
  }
}

std::optional<KeypointClip> read_mediapipe_fast(std::string_view text, const std::string& name,
                                                const KeypointReadOptions& options) {
  simdjson::dom::element doc;
  if (!parse_fast(text, doc)) return std::nullopt;
  return mediapipe_fast_from_dom(doc, name, options);
}

Result<KeypointClip> read_mediapipe_doc(const Json& doc, const std::string& name,
                                        const KeypointReadOptions& options) {
  KEYRIG_TRY_STATUS(check_point_limit(name, options));
  const WhereFn at = [&name](const std::string& ptr) { return json_where(name, ptr); };
  Builder b = make_builder(name, options);
  const Json* frames = &doc;
  std::string fptr;
  const Json* fps_value = nullptr;
  if (doc.is_object()) {
    const auto fr = doc.find("frames");
    if (fr == doc.end())
      return make_error(ErrorCode::Format,
                        "expected MediaPipe landmarks: an array of frames or {\"fps\": N, "
                        "\"frames\": [...]}, found an object without \"frames\"",
                        at("/frames"));
    frames = &*fr;
    fptr = "/frames";
    if (const auto fps = doc.find("fps"); fps != doc.end()) {
      if (!fps->is_number() || !(fps->get<double>() > 0.0))
        return make_error(ErrorCode::Format,
                          "expected \"fps\" to be a positive number, found " + describe(*fps),
                          at("/fps"));
      fps_value = &*fps;
      b.clip.fps = fps->get<double>();
    }
  }
  if (!frames->is_array())
    return make_error(ErrorCode::Format, "expected an array of frames, found " + describe(*frames),
                      at(fptr));
  // A top-level array of landmark objects is a single frame (a one-line JSON Lines file).
  if (frames == &doc && !frames->empty() && (*frames)[0].is_object() && (*frames)[0].contains("x")) {
    KEYRIG_TRY_STATUS(read_frame(*frames, fptr, at, b));
  } else {
    for (std::size_t f = 0; f < frames->size(); ++f)
      KEYRIG_TRY_STATUS(read_frame((*frames)[f], pointer_join(fptr, f), at, b));
  }
  return finish(std::move(b), fps_value, at);
}

bool looks_like_json_lines(std::string_view text, int max_depth) {
  std::size_t pos = 0;
  std::string_view first;
  int lines = 0;
  while (pos <= text.size() && lines < 2) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    if (!is_blank(line)) {
      if (lines == 0) first = line;
      ++lines;
    }
    pos = end + 1;
  }
  if (lines < 2) return false;
  const std::size_t last = first.find_last_not_of(" \t\r");
  if (last == std::string_view::npos || (first[last] != ']' && first[last] != '}')) return false;
  return parse_json(first, "", max_depth).ok();
}

Result<KeypointClip> read_mediapipe(std::string_view text, const std::string& name,
                                    const KeypointReadOptions& options) {
  text = strip_bom(text);
  if (!looks_like_json_lines(text, options.limits.max_json_depth)) {
    if (std::optional<KeypointClip> fast = read_mediapipe_fast(text, name, options)) return std::move(*fast);
    Result<Json> doc = parse_json(text, name, options.limits.max_json_depth);
    if (!doc) return doc.error();
    return read_mediapipe_doc(*doc, name, options);
  }
  // JSON Lines: one frame per non-blank line.
  KEYRIG_TRY_STATUS(check_point_limit(name, options));
  Builder b = make_builder(name, options);
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (is_blank(line)) continue;
    Result<Json> frame = parse_json(line, name, options.limits.max_json_depth, line_no);
    if (!frame) {
      Error e = frame.error();
      // Pointer-located errors (overflow, depth) become "file:line: pointer".
      if (e.code != ErrorCode::Parse && e.where.rfind(name + ": ", 0) == 0)
        e.where = name + ":" + std::to_string(line_no) + e.where.substr(name.size());
      return e;
    }
    const WhereFn at = [&name, line_no](const std::string& ptr) {
      return name + ":" + std::to_string(line_no) + (ptr.empty() ? std::string() : ": " + ptr);
    };
    KEYRIG_TRY_STATUS(read_frame(*frame, "", at, b));
  }
  const WhereFn at_end = [&name](const std::string&) { return name; };
  return finish(std::move(b), nullptr, at_end);
}

}  // namespace keyrig::io::keypoints_detail
