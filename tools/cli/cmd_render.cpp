// `keyrig render MODEL [ANIMATED] -o OUT.png`: an offscreen picture (or contact sheet) of the
// skinned rig with its skeleton and, with --keypoints, the keypoints on top.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "cli.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/pipeline/evaluate.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#ifdef KEYRIG_HAVE_RENDER
#include "keyrig/render/render.hpp"
#endif

namespace keyrig::cli {

namespace {

// "3", "0,10,20", "0-99" or "0-99:10" (inclusive ranges with a step), comma-separated.
Result<std::vector<int>> parse_frames(const std::string& text, int frame_count) {
  std::vector<int> out;
  size_t pos = 0;
  auto bad = [&](const std::string& why) {
    return make_error(ErrorCode::InvalidArgument,
                      why + " in '" + text + "' (expected e.g. 0,10,20 or 0-99:10)", "--frames");
  };
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    pos = comma + 1;
    char* end = nullptr;
    const long a = std::strtol(item.c_str(), &end, 10);
    if (end == item.c_str()) return bad("not a frame number: '" + item + "'");
    long b = a, step = 1;
    if (*end == '-') {
      const char* s = end + 1;
      b = std::strtol(s, &end, 10);
      if (end == s) return bad("range without an end: '" + item + "'");
      if (*end == ':') {
        s = end + 1;
        step = std::strtol(s, &end, 10);
        if (end == s || step <= 0) return bad("bad step in '" + item + "'");
      }
    }
    if (*end != '\0') return bad("unexpected '" + std::string(end) + "'");
    if (a < 0 || b < a || b >= frame_count)
      return make_error(ErrorCode::InvalidArgument,
                        "frames " + item + " out of range: there are " +
                            std::to_string(frame_count) + " frames (0.." +
                            std::to_string(frame_count - 1) + ")",
                        "--frames");
    for (long f = a; f <= b; f += step) out.push_back(static_cast<int>(f));
    if (out.size() > 400) return bad("more than 400 frames");
  }
  return out;
}

}  // namespace

int run_render([[maybe_unused]] const RenderArgs& a) {  // unused without the renderer
#ifndef KEYRIG_HAVE_RENDER
  return report(make_error(ErrorCode::Unsupported,
                           "this keyrig was built without OSMesa (KEYRIG_BUILD_RENDER=OFF)",
                           "render"));
#else
  if (io::file_extension(a.output) != ".png")
    return report(make_error(ErrorCode::InvalidArgument, "the output must end in .png", a.output));
  if (auto s = check_output_not_input(a.output, {a.model, a.animated, a.keypoints, a.map}); !s) return report(s.error());
  const pipeline::RigFileOptions ro{.bvh_units = a.model_units, .bvh_up = a.model_up};
  auto model = read_model_file(a.model, ro);
  if (!model) return report(model.error());
  const skeleton::Skeleton& rig = model->skeleton;
  std::optional<pipeline::RigFile> animated;
  if (!a.animated.empty()) {
    auto an = a.animated == a.model ? model : pipeline::read_rig_file(a.animated, ro);
    if (!an) return report(an.error());
    if (an->animations.empty())
      return report(make_error(ErrorCode::InvalidArgument, "the file has no animation to render",
                               a.animated));
    animated = std::move(*an);
  }

  // How `keyrig pose` moved the keypoints (checked whether or not they are drawn).
  auto motion = keypoint_motion_options(a.root_motion, a.depth, a.keypoints, a.confidence);
  if (!motion) return report(motion.error());
  const pipeline::EvaluateOptions& eo = *motion;

  // Frame times: the keypoints' when given, else the animation's keys, else the rest pose.
  std::optional<keypoints::KeypointClip> clip;
  double root_scale = 1.0;
  int root_joint = -1;
  if (!a.keypoints.empty()) {
    pipeline::KeypointSourceOptions ko;
    ko.layout = a.layout;
    ko.units = a.units;
    ko.up = a.up;
    std::string kp_note;
    auto c = pipeline::read_keypoint_source(a.keypoints, ko, rig, &kp_note);
    if (!c) return report(c.error());
    print_notes(kp_note);
    if (c->frame_count() == 0)
      return report(make_error(ErrorCode::Format, "the keypoint clip has no frames", a.keypoints));
    solve::SolveParams sp;
    sp.min_confidence = a.confidence;
    auto s = pipeline::keypoint_root_scale(rig, *c, sp, a.map, &root_joint);
    if (!s) return report(s.error());
    root_scale = *s;
    clip = std::move(*c);
  }
  std::vector<double> times;
  double offset = 0.0;
  if (clip) {
    times = clip->times_s;
    offset = times.front();
  } else if (animated) {
    times = animated->animations.back().key_times();
  }
  if (times.empty()) times = {0.0};
  const int frame_count = static_cast<int>(times.size());
  std::vector<int> frames;
  if (!a.frames.empty()) {
    auto f = parse_frames(a.frames, frame_count);
    if (!f) return report(f.error());
    frames = std::move(*f);
  } else {
    const int n = std::min(frame_count, 12);
    for (int i = 0; i < n; ++i)
      frames.push_back(
          n == 1 ? 0 : static_cast<int>(std::lround(double(i) * (frame_count - 1) / (n - 1))));
  }
  std::vector<double> frame_times;
  for (int f : frames) frame_times.push_back(times[static_cast<size_t>(f)]);
  std::vector<skeleton::Pose> poses(frames.size(), skeleton::rest_pose(rig));
  if (animated) {
    auto p = pipeline::sample_last_animation(rig, *animated, frame_times, offset);
    if (!p) return report(p.error());
    poses = std::move(*p);
  }
  // The keypoints where `keyrig pose` put them: moved by their feet when it moved the subject
  // (MediaPipe, lifters: hips held in place), so that they stand on the animated rig.
  if (clip && animated) {
    // Whether the animation travels is read over the whole clip (at most 2000 evenly spaced
    // frames), not only the frames drawn: --frames must not decide where the keypoints are.
    std::vector<double> decide_times;
    const size_t step = (clip->times_s.size() + 1999) / 2000;
    for (size_t f = 0; f < clip->times_s.size(); f += step) decide_times.push_back(clip->times_s[f]);
    auto decide = pipeline::sample_last_animation(rig, *animated, decide_times, offset);
    if (!decide) return report(decide.error());
    auto moved = pipeline::keypoints_as_posed(rig, *decide, *clip, root_joint, eo);
    if (!moved) return report(moved.error());
    if (*moved) {
      clip = std::move(**moved);
      std::printf("keyrig: keypoints moved by their feet, as `keyrig pose` moved the subject (--root-motion keep: as given)\n");
    }
  }
  std::vector<std::vector<math::Vec3>> points(frames.size());
  std::vector<std::vector<float>> conf(frames.size());
  std::vector<math::Vec3> all_points;
  if (clip)
    for (size_t i = 0; i < frames.size(); ++i)
      for (int p = 0; p < clip->point_count(); ++p) {
        points[i].push_back(root_scale * clip->position(frames[i], p));
        conf[i].push_back(clip->conf(frames[i], p));
        if (conf[i].back() >= a.confidence) all_points.push_back(points[i].back());
      }

  // Every frame is kept in memory and copied into the sheet (3 bytes per pixel, twice): a sheet of
  // 90 frames of 4096 × 4096 took 14 GB and crashed. 2^28 pixels is a 16384 × 16384 sheet.
  // The sheet's grid as render::contact_sheet lays it out (empty cells count: 16 frames in 15
  // columns take two rows).
  constexpr double kMaxSheetPixels = 268435456.0;
  const render::SheetGrid grid = render::sheet_grid(static_cast<int>(frames.size()), a.columns);
  const double sheet_pixels = static_cast<double>(grid.columns) * grid.rows * a.width * a.height;
  if (sheet_pixels > kMaxSheetPixels)
    return report(make_error(ErrorCode::InvalidArgument,
                             std::to_string(frames.size()) + " frames of " + std::to_string(a.width) + "x" +
                                 std::to_string(a.height) + " make a sheet of " + std::to_string(std::llround(sheet_pixels / 1e6)) +
                                 " million pixels, more than the 268 million a sheet may have: render fewer frames or smaller",
                             "--frames"));
  auto renderer = render::OffscreenRenderer::create(a.width, a.height);
  if (!renderer) return report(renderer.error());
  const render::Framing framing = render::frame_bounds(rig, model->meshes, poses, all_points);
  std::vector<render::Image> images;
  for (size_t i = 0; i < frames.size(); ++i) {
    render::Scene scene;
    scene.skeleton = &rig;
    scene.meshes = model->meshes;
    scene.pose = &poses[i];
    scene.keypoints = points[i];
    scene.keypoint_confidence = conf[i];
    scene.min_confidence = a.confidence;
    char label[96];
    std::snprintf(label, sizeof label, "frame %d  t = %.2f s", frames[i], frame_times[i] - offset);
    if (animated || clip) scene.label = label;
    images.push_back(renderer->render(scene, framing));
  }
  const render::Image out =
      images.size() == 1 ? images.front() : render::contact_sheet(images, a.columns);
  if (auto w = render::write_png(a.output, out); !w) return report(w.error(), true);
  std::printf("keyrig: rendered %zu frame%s of %s (%dx%d each) to %s (%dx%d)\n", images.size(),
              images.size() == 1 ? "" : "s",
              a.animated.empty() ? a.model.c_str() : a.animated.c_str(), a.width, a.height,
              a.output.c_str(), out.width, out.height);
  return kExitOk;
#endif
}

}  // namespace keyrig::cli
