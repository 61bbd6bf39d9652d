// `keyrig eval MODEL ANIMATED KEYPOINTS`: how closely an animation follows its keypoints.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "cli.hpp"
#include "keyrig/io/eval_report_io.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/keypoints/frame_rate.hpp"
#include "keyrig/pipeline/evaluate.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#ifdef KEYRIG_HAVE_RENDER
#include "keyrig/render/render.hpp"
#endif

namespace keyrig::cli {

namespace {

std::string deg(double v) {
  if (!std::isfinite(v)) return "     -";
  char b[32];
  std::snprintf(b, sizeof b, "%6.2f", v);
  return b;
}

std::string mm(double metres) {
  if (!std::isfinite(metres)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", metres * 1000.0);
  return b;
}

std::string num(double v, const char* f = "%.3f") {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void print_table(const eval::EvaluationReport& r) {
  std::printf("keyrig eval: %s (animation '%s') against %s: %d frames at %.2f fps\n",
              r.animated.c_str(), r.animation.c_str(), r.keypoints.c_str(), r.frame_count, r.fps);
  std::printf("map: %s\n\n", r.map.c_str());
  std::printf("Direction error per map reference (degrees; frames with confident points):\n");
  std::printf("  %-40s %-18s %6s %6s %6s %6s %6s\n", "reference", "joint", "median", "mean", "p95",
              "max", "frames");
  for (const auto& rr : r.references)
    std::printf("  %-40s %-18s %s %s %s %s %6ld\n", rr.label.c_str(), rr.joint.c_str(),
                deg(rr.error_deg.median).c_str(), deg(rr.error_deg.mean).c_str(),
                deg(rr.error_deg.p95).c_str(), deg(rr.error_deg.max).c_str(), rr.error_deg.count);
  const auto& a = r.direction_deg;
  std::printf("  %-40s %-18s %s %s %s %s %6ld\n", "all references, all frames", "",
              deg(a.median).c_str(), deg(a.mean).c_str(), deg(a.p95).c_str(), deg(a.max).c_str(),
              a.count);
  std::printf("  median over references of their medians: %s deg\n\n",
              deg(r.per_reference_median_deg.median).c_str());
  std::printf("Positions (%d joints with a keypoint, rig metres, root scale %.4f):\n",
              r.position_joints, r.root_scale);
  std::printf("  MPJPE %s, Procrustes-aligned MPJPE %s; proportions differ by %.1f%%\n",
              mm(r.mpjpe_m.value).c_str(), mm(r.pa_mpjpe_m.value).c_str(),
              100.0 * r.proportion_mismatch);
  std::printf("  note: %s\n\n", r.position_note.c_str());
  std::printf(
      "Input (tracker):  jitter %s m/s², bone-length drift %s%%, %d of %d frames with held joints "
      "(%ld "
      "joint-frames of %d driven joints)\n",
      num(r.input_jitter_mps2.value, "%.2f").c_str(),
      num(100.0 * r.input_bone_length_drift.value, "%.1f").c_str(), r.frames_with_held_joints,
      r.frame_count, r.held_joint_frames, r.driven_joints);
  std::printf("Output (solver):  jitter %s m/s²\n",
              num(r.output_jitter_mps2.value, "%.2f").c_str());
  for (const auto& f : r.feet)
    std::printf(
        "Foot %-12s contact frames input %d, output %d; skating input %s (max %s), output %s (max "
        "%s)\n",
        f.name.c_str(), f.input_contact_frames, f.output_contact_frames,
        mm(f.input.mean_drift.value).c_str(), mm(f.input.max_drift).c_str(),
        mm(f.output.mean_drift.value).c_str(), mm(f.output.max_drift).c_str());
}

}  // namespace

int run_eval(const EvalArgs& a) {
#ifdef KEYRIG_HAVE_RENDER
  const bool png_ok = true;
#else
  const bool png_ok = false;
#endif
  const std::string plot_ext = io::file_extension(a.plot);
  if (!a.plot.empty() && plot_ext != ".svg" && !(plot_ext == ".png" && png_ok))
    return report(make_error(ErrorCode::Unsupported,
                             std::string("the plot is written as ") +
                                 (png_ok ? ".svg or .png" : ".svg (this build has no renderer)") +
                                 ", got '" + plot_ext + "'",
                             a.plot));
  if (!a.json.empty() && io::file_extension(a.json) != ".json")
    return report(
        make_error(ErrorCode::InvalidArgument, "the JSON report must end in .json", a.json));
  for (const auto& [out, flag] : {std::pair{a.json, "--json"}, std::pair{a.plot, "--plot"}}) {
    if (auto s = check_output_not_input(out, {a.model, a.animated, a.keypoints, a.map}, flag); !s)
      return report(s.error());
    // Both folders checked before either file is written: a run that fails on the second output
    // must not have replaced the first.
    const std::filesystem::path dir = std::filesystem::path(out).parent_path();
    std::error_code ec;
    if (!out.empty() && !dir.empty() && !std::filesystem::is_directory(dir, ec))
      return report(make_error(ErrorCode::Io, "no such folder: " + dir.string(), out), true);
  }
  auto motion = keypoint_motion_options(a.root_motion, a.depth, a.keypoints, a.confidence);
  if (!motion) return report(motion.error());
  pipeline::EvaluateOptions eo = std::move(*motion);
  eo.map_path = a.map;
  if (auto s = eo.params.validate(); !s)
    return report(make_error(s.error().code, s.error().message, "--confidence"));

  const pipeline::RigFileOptions ro{.bvh_units = a.model_units, .bvh_up = a.model_up};
  auto model = read_model_file(a.model, ro);
  if (!model) return report(model.error());
  auto animated = a.animated == a.model ? model : pipeline::read_rig_file(a.animated, ro);
  if (!animated) return report(animated.error());

  pipeline::KeypointSourceOptions ko;
  ko.layout = a.layout;
  ko.units = a.units;
  ko.up = a.up;
  ko.fps = a.fps;
  std::string kp_note;
  auto clip = pipeline::read_keypoint_source(a.keypoints, ko, model->skeleton, &kp_note);
  if (!clip) return report(clip.error());
  print_notes(kp_note);
  if (clip->frame_count() == 0)
    return report(make_error(ErrorCode::Format, "the keypoint clip has no frames", a.keypoints));

  // `keyrig pose` writes one key per keypoint frame from time 0: another length is another clip.
  if (!animated->animations.empty()) {
    const std::vector<double> keys = animated->animations.back().key_times();
    const double anim_s = keys.empty() ? 0.0 : keys.back();  // sampled from time 0
    const double clip_s = clip->times_s.back() - clip->times_s.front();
    const double frame_s = keypoints::nominal_frame_time_s(*clip);
    if (std::abs(anim_s - clip_s) > 1.5 * frame_s)
      std::fprintf(stderr,
                   "keyrig: warning: %s: its animation '%s' lasts %.3f s but %s lasts %.3f s (%d frames): "
                   "was it posed from this clip? Frames past the shorter one's end are measured on its last "
                   "pose or not at all\n",
                   a.animated.c_str(), animated->animations.back().name.c_str(), anim_s, a.keypoints.c_str(), clip_s,
                   clip->frame_count());
  }
  auto poses = pipeline::sample_last_animation(model->skeleton, *animated, clip->times_s,
                                               clip->times_s.front());
  if (!poses) return report(poses.error());
  auto r = pipeline::evaluate(model->skeleton, *poses, *clip, eo);
  if (!r) return report(r.error());
  r->model = a.model;
  r->animated = a.animated;
  r->animation = animated->animations.back().name;

  print_table(*r);
  if (!a.json.empty()) {
    if (auto w = io::write_eval_json(a.json, *r); !w) return report(w.error(), true);
    std::printf("keyrig: wrote %s\n", a.json.c_str());
  }
  if (!a.plot.empty() && plot_ext == ".png") {
#ifdef KEYRIG_HAVE_RENDER
    auto renderer = render::OffscreenRenderer::create(960, 540);
    if (!renderer) return report(renderer.error());
    std::vector<double> t;
    for (double x : r->times_s) t.push_back(x - r->times_s.front());
    const std::vector<render::OffscreenRenderer::ChartPanel> panels{
        {"Direction error per frame (degrees)",
         "deg",
         {{&r->frame_direction_mean_deg, {31, 119, 180}, "mean over references"},
          {&r->frame_direction_max_deg, {255, 127, 14}, "max"}}},
        {"Jitter (acceleration) per frame (m/s2)",
         "m/s2",
         {{&r->frame_input_jitter_mps2, {44, 160, 44}, "input (keypoints)"},
          {&r->frame_output_jitter_mps2, {214, 39, 40}, "output (rig joints)"}}}};
    if (auto w = render::write_png(a.plot, renderer->chart(t, panels)); !w)
      return report(w.error(), true);
    std::printf("keyrig: wrote %s\n", a.plot.c_str());
#endif
  } else if (!a.plot.empty()) {
    if (auto w = io::write_eval_svg(a.plot, *r); !w) return report(w.error(), true);
    std::printf("keyrig: wrote %s\n", a.plot.c_str());
  }
  return kExitOk;
}

}  // namespace keyrig::cli
