// Keypoint readers: parse speed in MB/s (bytes of input per second) of a 60 s, 30 fps
// MediaPipe-33 clip (1801 frames) as MediaPipe world-landmark JSON and as keyrig keypoints JSON,
// read from memory (the file overloads add one read of the file). Warm: the text is in memory
// and in cache as far as it fits.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/io/keypoints_io.hpp"

namespace keyrig::bench {
namespace {

const keypoints::KeypointClip& clip_60s() {
  static const keypoints::KeypointClip clip = [] {
    demo::SyntheticMotion m;
    m.duration_s = 60.0;
    return demo::synthesize_mediapipe_clip(m);
  }();
  return clip;
}

void run_parse(benchmark::State& state, const std::string& text, const std::string& name) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(text.data()), text.size());
  for (auto _ : state) {
    auto clip = io::read_keypoints_from_memory(bytes, name);
    if (!clip) {
      state.SkipWithError(clip.error().to_string().c_str());
      break;
    }
    benchmark::DoNotOptimize(clip->positions.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
  state.counters["input_MB"] = static_cast<double>(text.size()) / 1e6;
}

void BM_ParseKeypoints_MediaPipeJson(benchmark::State& state) {
  static const std::string text = demo::to_mediapipe_world_json(clip_60s());
  run_parse(state, text, "bench.json");
}

void BM_ParseKeypoints_KeyrigJson(benchmark::State& state) {
  static const std::string text = io::keypoints_to_json(clip_60s());
  run_parse(state, text, "bench.json");
}

BENCHMARK(BM_ParseKeypoints_MediaPipeJson)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseKeypoints_KeyrigJson)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace keyrig::bench
