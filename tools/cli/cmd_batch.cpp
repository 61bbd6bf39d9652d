// `keyrig batch MODEL CLIPS... -o OUTDIR [--jobs N]`: `keyrig pose` over several clips at once,
// one clip per worker thread. Each output is OUTDIR/<clip stem>.glb (or .gltf) and is
// byte-identical to what `keyrig pose MODEL CLIP -o OUTDIR/<stem>.glb` writes (tested): the model
// is read once and shared read-only, every clip goes through the same pipeline calls.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"

namespace keyrig::cli {

namespace {

struct Job {
  std::string clip, output;
  std::optional<Error> error;
  bool writing = false;
  std::string summary;
};

void run_job(const BatchArgs& a, const io::GltfModel& model, std::optional<double> sole, const solve::SolveParams& params, int threads,
             Job& job) {
  PoseArgs pa = a.options;
  pa.keypoints = job.clip;
  auto clip = read_pose_clip(pa, model.skeleton);
  if (!clip) return void(job.error = clip.error());
  auto options = parse_pose_options(pa);
  if (!options) return void(job.error = options.error());
  options->threads = threads;
  options->rest_sole_height_m = sole;
  auto result = pipeline::pose_clip(model.skeleton, *clip, params, pa.map, {}, *options);
  if (!result) return void(job.error = result.error());
  const io::NewAnimation anim = pipeline::to_new_animation(result->solved, io::file_stem(job.clip));
  if (auto w = io::export_gltf_with_animation(model, anim, job.output); !w) {
    job.error = w.error();
    job.writing = true;
    return;
  }
  job.summary = "keyrig: posed " + std::to_string(clip->frame_count()) + " frames of " + job.clip + " with the " +
                result->map.description + "; wrote " + job.output;
}

}  // namespace

int run_batch(const BatchArgs& a) {
  if (a.format != ".glb" && a.format != ".gltf")
    return report(make_error(ErrorCode::InvalidArgument, "must be .glb or .gltf, got '" + a.format + "'", "--format"));
  if (io::file_extension(a.options.model) == ".bvh")
    return report(make_error(ErrorCode::InvalidArgument,
                             "batch takes a glTF model; pose each clip onto a BVH rig with `keyrig pose`",
                             a.options.model));
  if (a.jobs < 0) return report(make_error(ErrorCode::InvalidArgument, "must be >= 0", "--jobs"));
  solve::SolveParams params;
  params.min_confidence = a.options.confidence;
  if (auto s = params.validate(); !s) return report(make_error(s.error().code, s.error().message, "--confidence"));
  std::vector<Job> jobs;
  std::set<std::string> stems;
  for (const auto& c : a.clips) {
    const std::string stem = io::file_stem(c);
    if (!stems.insert(stem).second)
      return report(make_error(ErrorCode::InvalidArgument,
                               "two clips are named '" + stem + "': their outputs would overwrite each other", c));
    jobs.push_back({c, (std::filesystem::path(a.out_dir) / (stem + a.format)).string(), {}, false, {}});
    if (auto s = check_output_not_input(jobs.back().output, {a.options.model, a.options.map, c}, "-o"); !s)
      return report(s.error());
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out_dir, ec);
  if (ec) return report(make_error(ErrorCode::Io, "cannot create the folder: " + ec.message(), a.out_dir), true);
  auto model = io::load_gltf(a.options.model);
  if (!model) return report(model.error());

  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const size_t workers = std::min(jobs.size(), static_cast<size_t>(a.jobs > 0 ? static_cast<unsigned>(a.jobs) : hw));
  // The cores left over when there are fewer clips than cores go to each clip's own stages.
  const int per_clip = static_cast<int>(std::max<size_t>(1, hw / std::max<size_t>(1, workers)));
  std::atomic<size_t> next{0};
  const std::optional<double> sole = pipeline::rest_sole_height(model->skeleton, model->meshes);  // once per model
  auto work = [&] {
    for (size_t k; (k = next.fetch_add(1)) < jobs.size();) run_job(a, *model, sole, params, per_clip, jobs[k]);
  };
  std::vector<std::thread> threads;
  for (size_t t = 1; t < workers; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();

  // Report in the order given; the exit code is the first failure's.
  int rc = kExitOk;
  size_t failed = 0;
  for (const auto& j : jobs) {
    if (j.error) {
      const int code = report(*j.error, j.writing);
      if (rc == kExitOk) rc = code;
      ++failed;
    } else {
      std::printf("%s\n", j.summary.c_str());
    }
  }
  std::printf("keyrig batch: %zu of %zu clips posed into %s using %zu worker threads\n", jobs.size() - failed,
              jobs.size(), a.out_dir.c_str(), std::max<size_t>(1, workers));
  return rc;
}

}  // namespace keyrig::cli
