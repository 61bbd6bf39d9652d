#include "keyrig/eval/noise_model.hpp"

#include <cmath>
#include <random>
#include <string>

#include "keyrig/keypoints/body_parts.hpp"

namespace keyrig::eval {

namespace {

Status check(bool ok, const char* field, const std::string& expected) {
  if (ok) return Ok{};
  return make_error(ErrorCode::InvalidArgument, std::string("NoiseParams::") + field + ": expected " + expected);
}

}  // namespace

Status NoiseParams::validate() const {
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  auto probability = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  KEYRIG_TRY_STATUS(check(non_negative(position_sigma_m), "position_sigma_m", "a finite value ≥ 0"));
  KEYRIG_TRY_STATUS(check(non_negative(depth_sigma_m), "depth_sigma_m", "a finite value ≥ 0"));
  KEYRIG_TRY_STATUS(check(std::isfinite(depth_scale) && depth_scale > 0.0, "depth_scale", "a finite value > 0"));
  KEYRIG_TRY_STATUS(check(std::isfinite(depth_bias_m), "depth_bias_m", "a finite value"));
  KEYRIG_TRY_STATUS(check(camera_axis.allFinite() && camera_axis.norm() > 1e-9, "camera_axis",
                          "a finite, non-zero direction"));
  KEYRIG_TRY_STATUS(check(probability(dropout_probability), "dropout_probability", "a value in [0, 1]"));
  KEYRIG_TRY_STATUS(check(dropout_max_frames >= 1, "dropout_max_frames", "≥ 1"));
  KEYRIG_TRY_STATUS(check(probability(swap_probability), "swap_probability", "a value in [0, 1]"));
  KEYRIG_TRY_STATUS(check(swap_frames >= 1, "swap_frames", "≥ 1"));
  KEYRIG_TRY_STATUS(check(probability(teleport_probability), "teleport_probability", "a value in [0, 1]"));
  KEYRIG_TRY_STATUS(check(non_negative(teleport_distance_m), "teleport_distance_m", "a finite value ≥ 0"));
  return Ok{};
}

Result<NoisyClip> add_noise(const keypoints::KeypointClip& clean, const NoiseParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  NoisyClip out{clean, {}};
  keypoints::KeypointClip& c = out.clip;
  const int n = c.point_count();
  const int frames = c.frame_count();
  const math::Vec3 axis = params.camera_axis.normalized();
  const auto pairs = keypoints::mirror_pairs(c.names);
  out.log.swapped.assign(static_cast<size_t>(frames), false);
  out.log.dropped.assign(c.positions.size(), false);
  out.log.teleported.assign(c.positions.size(), false);

  std::mt19937_64 rng(params.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto chance = [&](double p) { return p > 0.0 && uniform(rng) < p; };
  auto random_direction = [&]() {
    for (;;) {
      const math::Vec3 v(normal(rng), normal(rng), normal(rng));
      if (v.norm() > 1e-9) return math::Vec3(v.normalized());
    }
  };

  int swap_left = 0;
  std::vector<int> dropout_left(static_cast<size_t>(n), 0);
  for (int f = 0; f < frames; ++f) {
    const size_t base = static_cast<size_t>(f) * static_cast<size_t>(n);
    auto idx = [&](int p) { return base + static_cast<size_t>(p); };
    auto live = [&](int p) { return clean.confidence[idx(p)] > 0.0f; };
    // 1. depth scale and bias about the frame's mean depth.
    if (params.depth_scale != 1.0 || params.depth_bias_m != 0.0) {
      double mean = 0.0;
      int count = 0;
      for (int p = 0; p < n; ++p)
        if (live(p)) { mean += axis.dot(c.positions[idx(p)]); ++count; }
      if (count > 0) mean /= count;
      for (int p = 0; p < n; ++p) {
        if (!live(p)) continue;
        const double d = axis.dot(c.positions[idx(p)]);
        const double d_new = mean + params.depth_scale * (d - mean) + params.depth_bias_m;
        c.positions[idx(p)] += (d_new - d) * axis;
      }
    }
    // 2. Gaussian noise.
    for (int p = 0; p < n; ++p) {
      if (!live(p)) continue;
      if (params.position_sigma_m > 0.0)
        c.positions[idx(p)] += params.position_sigma_m * math::Vec3(normal(rng), normal(rng), normal(rng));
      if (params.depth_sigma_m > 0.0) c.positions[idx(p)] += params.depth_sigma_m * normal(rng) * axis;
    }
    // 3. left/right swaps.
    if (swap_left == 0 && chance(params.swap_probability)) swap_left = params.swap_frames;
    if (swap_left > 0) {
      --swap_left;
      out.log.swapped[static_cast<size_t>(f)] = true;
      ++out.log.swap_frame_count;
      for (const auto& [l, r] : pairs) {
        std::swap(c.positions[idx(l)], c.positions[idx(r)]);
        std::swap(c.confidence[idx(l)], c.confidence[idx(r)]);
      }
    }
    // 4. teleports.
    for (int p = 0; p < n; ++p) {
      if (!chance(params.teleport_probability) || c.confidence[idx(p)] <= 0.0f) continue;
      c.positions[idx(p)] += params.teleport_distance_m * random_direction();
      out.log.teleported[idx(p)] = true;
      ++out.log.teleport_count;
    }
    // 5. dropouts.
    for (int p = 0; p < n; ++p) {
      int& left = dropout_left[static_cast<size_t>(p)];
      if (left == 0 && chance(params.dropout_probability))
        left = std::uniform_int_distribution<int>(1, params.dropout_max_frames)(rng);
      if (left == 0) continue;
      --left;
      if (c.confidence[idx(p)] <= 0.0f) continue;
      c.confidence[idx(p)] = 0.0f;
      c.positions[idx(p)] = params.dropout_garbage
                                ? math::Vec3(c.positions[idx(p)] +
                                             math::Vec3(uniform(rng), uniform(rng), uniform(rng)) * 2.0 -
                                             math::Vec3::Ones())
                                : math::Vec3::Zero();
      out.log.dropped[idx(p)] = true;
      ++out.log.dropout_count;
    }
  }
  return out;
}

}  // namespace keyrig::eval
