#include <cmath>
#include <nlohmann/json.hpp>

#include "keyrig/io/eval_report_io.hpp"
#include "keyrig/io/file.hpp"

namespace keyrig::io {

namespace {

using nlohmann::json;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json series(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}

json summary(const eval::Summary& s) {
  return {{"mean", num(s.mean)},
          {"median", num(s.median)},
          {"p95", num(s.p95)},
          {"max", num(s.max)},
          {"count", s.count}};
}

json measure(const eval::Measure& m) { return {{"value", num(m.value)}, {"count", m.count}}; }

json skating(const eval::Skating& s) {
  return {{"mean_drift_m", num(s.mean_drift.value)},
          {"segments", s.mean_drift.count},
          {"max_drift_m", num(s.max_drift)}};
}

}  // namespace

std::string format_eval_json(const eval::EvaluationReport& r) {
  json j;
  j["format"] = "keyrig.eval";
  j["version"] = 1;
  j["inputs"] = {{"model", r.model},
                 {"animated", r.animated},
                 {"keypoints", r.keypoints},
                 {"animation", r.animation},
                 {"map", r.map},
                 {"frames", r.frame_count},
                 {"fps", num(r.fps)},
                 {"min_confidence", r.min_confidence}};
  j["summary"] = {{"direction_error_deg", summary(r.direction_deg)},
                  {"reference_median_deg", summary(r.per_reference_median_deg)},
                  {"mpjpe_m", num(r.mpjpe_m.value)},
                  {"pa_mpjpe_m", num(r.pa_mpjpe_m.value)},
                  {"positions_comparable", r.positions_comparable},
                  {"input_jitter_mps2", num(r.input_jitter_mps2.value)},
                  {"output_jitter_mps2", num(r.output_jitter_mps2.value)},
                  {"input_bone_length_drift", num(r.input_bone_length_drift.value)},
                  {"frames_with_held_joints", r.frames_with_held_joints}};
  json refs = json::array();
  for (const auto& rr : r.references)
    refs.push_back(
        {{"label", rr.label}, {"joint", rr.joint}, {"error_deg", summary(rr.error_deg)}});
  j["references"] = refs;
  j["positions"] = {{"root_scale", num(r.root_scale)},
                    {"joints", r.position_joints},
                    {"mpjpe_m", measure(r.mpjpe_m)},
                    {"pa_mpjpe_m", measure(r.pa_mpjpe_m)},
                    {"proportion_mismatch", num(r.proportion_mismatch)},
                    {"comparable", r.positions_comparable},
                    {"note", r.position_note}};
  j["motion"] = {{"input_bone_length_drift", measure(r.input_bone_length_drift)},
                 {"input_jitter_mps2", measure(r.input_jitter_mps2)},
                 {"output_jitter_mps2", measure(r.output_jitter_mps2)}};
  json feet = json::array();
  for (const auto& f : r.feet)
    feet.push_back({{"joint", f.name},
                    {"input_contact_frames", f.input_contact_frames},
                    {"output_contact_frames", f.output_contact_frames},
                    {"input_skating", skating(f.input)},
                    {"output_skating", skating(f.output)}});
  j["feet"] = feet;
  j["held"] = {{"driven_joints", r.driven_joints},
               {"frames_with_held_joints", r.frames_with_held_joints},
               {"held_joint_frames", r.held_joint_frames}};
  json held = json::array();
  for (int h : r.frame_held_joints) held.push_back(h);
  j["frames"] = {{"time_s", series(r.times_s)},
                 {"direction_mean_deg", series(r.frame_direction_mean_deg)},
                 {"direction_max_deg", series(r.frame_direction_max_deg)},
                 {"mpjpe_m", series(r.frame_mpjpe_m)},
                 {"pa_mpjpe_m", series(r.frame_pa_mpjpe_m)},
                 {"input_jitter_mps2", series(r.frame_input_jitter_mps2)},
                 {"output_jitter_mps2", series(r.frame_output_jitter_mps2)},
                 {"held_joints", held}};
  return j.dump(1) + "\n";
}

Status write_eval_json(const std::string& path, const eval::EvaluationReport& report) {
  return write_file_atomic(path, format_eval_json(report));
}

}  // namespace keyrig::io
