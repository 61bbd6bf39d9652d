#include "keyrig/pipeline/keypoint_source.hpp"

#include <cmath>
#include <cstdlib>

#include "keyrig/io/bvh.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "keyrig/io/npy_io.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/pipeline/bvh_rest.hpp"
#include "keyrig/pipeline/bvh_units.hpp"
#include "keyrig/pipeline/keypoint_guess.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/skeleton_source.hpp"

namespace keyrig::pipeline {

namespace {

// Notes are '\n'-separated lines, each starting with its file.
void add_note(std::string& notes, const std::string& line) { notes += (notes.empty() ? "" : "\n") + line; }

}  // namespace

Result<double> parse_units(const std::string& units, double fallback) {
  if (units.empty()) return fallback;
  if (units == "m") return 1.0;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  char* end = nullptr;
  const double v = std::strtod(units.c_str(), &end);
  if (end == units.c_str() || *end != '\0' || !(v > 0.0) || !std::isfinite(v))
    return make_error(ErrorCode::InvalidArgument,
                      "expected m, cm, mm or a positive number, got '" + units + "'", "--units");
  return v;
}

Result<io::BvhClip> read_bvh_in_units(const std::string& path, const std::string& units, const std::string& up,
                                      std::string* note) {
  io::BvhReadOptions bo;
  bo.up = up.empty() ? "+y" : up;
  std::optional<double> mpu;
  if (!units.empty()) {
    auto u = parse_units(units, 0.01);
    if (!u) return u.error();
    mpu = *u;
  }
  if (mpu && !up.empty()) {
    bo.metres_per_unit = *mpu;
    return io::read_bvh(path, bo);
  }
  // Something to guess: from the file read in its own units and axes.
  bo.metres_per_unit = 1.0;
  bo.up = "+y";
  auto raw = io::read_bvh(path, bo);
  if (!raw) return raw.error();
  std::string said;
  auto say = [&](const std::string& line) { add_note(said, path + ": " + line); };
  if (up.empty()) {
    const BvhUpGuess g = guess_bvh_up(*raw);
    bo.up = g.up;
    if (g.up != "+y" || !g.from_rest) say("BVH up axis not given (--up): " + g.reason);
  } else {
    bo.up = up;
  }
  if (mpu) {
    bo.metres_per_unit = *mpu;
  } else {
    const BvhUnitsGuess g = guess_bvh_units(raw->skeleton);
    bo.metres_per_unit = g.metres_per_unit;
    say("BVH units not given (--units): " + g.reason);
  }
  if (note) *note = said;
  if (bo.metres_per_unit == 1.0 && bo.up == "+y") return raw;
  return io::read_bvh(path, bo);
}

Result<io::BvhClip> read_bvh_rig(const std::string& path, const std::string& units, const std::string& up,
                                 std::string* note) {
  auto clip = read_bvh_in_units(path, units, up, note);
  if (!clip) return clip;
  std::string rest_note;
  auto rig = bvh_rig_skeleton(*clip, &rest_note);
  if (!rig) return rig.error();
  clip->skeleton = std::move(*rig);
  if (note && !rest_note.empty()) add_note(*note, rest_note);
  return clip;
}

Result<keypoints::KeypointClip> read_keypoint_source(const std::string& path,
                                                     const KeypointSourceOptions& o,
                                                     const skeleton::Skeleton& rig, std::string* note) {
  const std::string ext = io::file_extension(path);
  if (ext == ".npy") {
    auto mpu = parse_units(o.units, 1.0);
    if (!mpu) return mpu.error();
    const auto layout = keypoints::layout_from_id(o.layout);
    if (!layout)
      return make_error(ErrorCode::InvalidArgument, "unknown layout '" + o.layout + "'",
                        "--layout");
    io::NpyKeypointOptions no;
    no.layout = *layout;
    no.metres_per_unit = *mpu;
    no.up = o.up.empty() ? "+y" : o.up;
    no.fps = o.fps.value_or(30.0);
    if (!o.units.empty() && !o.up.empty()) return io::read_npy_keypoints(path, no);
    // The format does not say its unit or up axis: guessed from the points in the file's own
    // (pipeline/keypoint_guess.hpp), then read in them.
    io::NpyKeypointOptions raw_options = no;
    raw_options.metres_per_unit = 1.0;
    raw_options.up = "+y";
    auto raw = io::read_npy_keypoints(path, raw_options);
    if (!raw) return raw;
    const KeypointFrameGuess g = guess_keypoint_frame(*raw);
    std::string said;
    if (o.units.empty()) {
      no.metres_per_unit = g.metres_per_unit;
      add_note(said, path + ": units not given (--units): " + g.units_reason);
    }
    if (o.up.empty()) {
      no.up = g.up;
      if (g.up != "+y" || !g.up_from_data) add_note(said, path + ": up axis not given (--up): " + g.up_reason);
    }
    if (note) *note = said;
    if (no.metres_per_unit == 1.0 && no.up == "+y") return raw;
    return io::read_npy_keypoints(path, no);
  }
  if (ext == ".bvh") {
    auto bvh = read_bvh_in_units(path, o.units, o.up, note);
    if (!bvh) return bvh.error();
    if (o.fps) bvh->frame_time_s = 1.0 / *o.fps;
    keypoints::KeypointClip clip = io::bvh_to_keypoints(*bvh);
    if (!names_match(rig, clip.names)) {
      const auto match = keypoints::match_humanoid(bvh->skeleton);
      if (match.has_core_bones())
        clip = humanoid_as_h36m(bvh->skeleton, match, io::bvh_frame_poses(*bvh), bvh->frame_time_s);
    }
    clip.source = path;
    return clip;
  }
  auto mpu = parse_units(o.units, 1.0);
  if (!mpu) return mpu.error();
  io::KeypointReadOptions ro;
  ro.fps = o.fps;
  ro.csv_metres_per_unit = *mpu;
  ro.csv_up = o.up.empty() ? "+y" : o.up;
  ro.marker_up = o.up;  // .c3d/.trc: empty = the format's default
  return io::read_keypoints(path, ro);
}

}  // namespace keyrig::pipeline
