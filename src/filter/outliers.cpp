#include "keyrig/filter/outliers.hpp"

#include <cassert>
#include <cmath>
#include <string>

#include "keyrig/keypoints/frame_rate.hpp"
#include "keyrig/keypoints/body_parts.hpp"

namespace keyrig::filter {

Status OutlierParams::validate() const {
  auto bad = [](const char* field, const char* expected) {
    return make_error(ErrorCode::InvalidArgument, std::string("OutlierParams::") + field + ": expected " + expected);
  };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0)) return bad("min_confidence", "a value in [0, 1]");
  if (!(swap_ratio > 0.0 && swap_ratio <= 1.0)) return bad("swap_ratio", "a value in (0, 1]");
  if (!non_negative(swap_margin_m)) return bad("swap_margin_m", "a finite value ≥ 0");
  if (!(std::isfinite(max_speed_mps) && max_speed_mps > 0.0)) return bad("max_speed_mps", "a finite value > 0");
  if (!non_negative(gate_margin_m)) return bad("gate_margin_m", "a finite value ≥ 0");
  if (!non_negative(short_gap_s)) return bad("short_gap_s", "a finite value ≥ 0");
  if (!non_negative(blend_s)) return bad("blend_s", "a finite value ≥ 0");
  if (!(filled_confidence >= 0.0f && filled_confidence <= 1.0f)) return bad("filled_confidence", "a value in [0, 1]");
  if (!(held_confidence >= 0.0f && held_confidence <= 1.0f)) return bad("held_confidence", "a value in [0, 1]");
  return Ok{};
}

OutlierReport& OutlierReport::operator+=(const OutlierReport& o) {
  swaps_repaired += o.swaps_repaired;
  gated += o.gated;
  filled += o.filled;
  held += o.held;
  return *this;
}

OutlierFilter::OutlierFilter(const std::vector<std::string>& point_names, const OutlierParams& params,
                             bool hold_gaps)
    : params_(params),
      hold_gaps_(hold_gaps),
      pairs_(keypoints::mirror_pairs(point_names)),
      tracks_(point_names.size()),
      previous_(point_names.size(), math::Vec3::Zero()),
      previous_valid_(point_names.size(), false),
      prediction_(point_names.size(), math::Vec3::Zero()),
      valid_(point_names.size(), false) {}

void OutlierFilter::reset() {
  std::fill(tracks_.begin(), tracks_.end(), Track{});
  std::fill(previous_valid_.begin(), previous_valid_.end(), false);
  body_ = math::Vec3::Zero();
  started_ = false;
  report_ = {};
}

void OutlierFilter::process(double t_s, std::span<math::Vec3> points, std::span<float> confidence) {
  const size_t n = tracks_.size();
  assert(points.size() == n && confidence.size() == n);
  const double min_c = params_.min_confidence;
  // 1. predictions from the body's motion up to the previous frame.
  for (size_t i = 0; i < n; ++i) {
    const Track& tr = tracks_[i];
    prediction_[i] = tr.last + (body_ - tr.body_at_last);
  }
  // 2. swaps.
  if (params_.repair_swaps) {
    for (const auto& [l, r] : pairs_) {
      const size_t a = static_cast<size_t>(l), b = static_cast<size_t>(r);
      if (!tracks_[a].ready || !tracks_[b].ready) continue;
      const bool has_a = confidence[a] >= min_c, has_b = confidence[b] >= min_c;
      if (has_a != has_b) {
        // One side seen: move it to the other slot when it is clearly the other side's point.
        const size_t seen = has_a ? a : b, other = has_a ? b : a;
        const double keep = (points[seen] - prediction_[seen]).norm();
        const double swap = (points[seen] - prediction_[other]).norm();
        if (swap < params_.swap_ratio * keep && keep - swap > params_.swap_margin_m) {
          std::swap(points[a], points[b]);
          std::swap(confidence[a], confidence[b]);
          ++report_.swaps_repaired;
        }
        continue;
      }
      if (!has_a) continue;
      const double keep = (points[a] - prediction_[a]).norm() + (points[b] - prediction_[b]).norm();
      const double swap = (points[a] - prediction_[b]).norm() + (points[b] - prediction_[a]).norm();
      if (swap < params_.swap_ratio * keep && keep - swap > params_.swap_margin_m) {
        std::swap(points[a], points[b]);
        std::swap(confidence[a], confidence[b]);
        ++report_.swaps_repaired;
      }
    }
  }
  // 3. velocity gate.
  for (size_t i = 0; i < n; ++i) {
    valid_[i] = confidence[i] >= min_c;
    if (!valid_[i] || !params_.gate || !tracks_[i].ready) continue;
    const double allowed = params_.max_speed_mps * (t_s - tracks_[i].last_t_s) + params_.gate_margin_m;
    if ((points[i] - prediction_[i]).norm() > allowed) {
      valid_[i] = false;
      confidence[i] = 0.0f;
      ++report_.gated;
    }
  }
  // Body motion: mean displacement of the points present in this and the previous frame.
  if (started_) {
    math::Vec3 sum = math::Vec3::Zero();
    int count = 0;
    for (size_t i = 0; i < n; ++i)
      if (valid_[i] && previous_valid_[i]) {
        sum += points[i] - previous_[i];
        ++count;
      }
    if (count > 0) body_ += sum / count;
  }
  const double dt = started_ ? t_s - previous_t_s_ : 0.0;
  // 4. accept, hold, blend.
  for (size_t i = 0; i < n; ++i) {
    Track& tr = tracks_[i];
    previous_valid_[i] = valid_[i];
    if (valid_[i]) previous_[i] = points[i];
    if (valid_[i]) {
      if (hold_gaps_ && tr.ready && tr.missing > 0) {
        const int by_time = dt > 0.0 ? static_cast<int>(std::lround(params_.blend_s / dt)) : 0;
        tr.blend_total = std::min(tr.missing, by_time);
        tr.blend_left = tr.blend_total;
        tr.hold_from = tr.last;
        tr.body_at_hold = tr.body_at_last;
      }
      tr.last = points[i];
      tr.last_t_s = t_s;
      tr.body_at_last = body_;
      tr.ready = true;
      tr.missing = 0;
      if (tr.blend_left > 0) {
        const math::Vec3 held = tr.hold_from + (body_ - tr.body_at_hold);
        const double u = 1.0 - static_cast<double>(tr.blend_left) / static_cast<double>(tr.blend_total + 1);
        points[i] = held + u * (points[i] - held);
        --tr.blend_left;
      }
      continue;
    }
    if (!tr.ready) continue;
    ++tr.missing;
    tr.blend_left = 0;
    if (hold_gaps_) {
      points[i] = tr.last + (body_ - tr.body_at_last);
      confidence[i] = params_.held_confidence;
      ++report_.held;
    }
  }
  previous_t_s_ = t_s;
  started_ = true;
}

Result<OutlierReport> fill_gaps(keypoints::KeypointClip& clip, const OutlierParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  OutlierReport report;
  const int frames = clip.frame_count();
  const int n = clip.point_count();
  if (frames == 0) return report;
  auto at = [&](int f, int p) { return static_cast<size_t>(f) * static_cast<size_t>(n) + static_cast<size_t>(p); };
  auto present = [&](int f, int p) { return clip.confidence[at(f, p)] >= params.min_confidence; };
  // Body motion, as OutlierFilter step 1.
  std::vector<math::Vec3> body(static_cast<size_t>(frames), math::Vec3::Zero());
  for (int f = 1; f < frames; ++f) {
    math::Vec3 sum = math::Vec3::Zero();
    int count = 0;
    for (int p = 0; p < n; ++p)
      if (present(f, p) && present(f - 1, p)) {
        sum += clip.positions[at(f, p)] - clip.positions[at(f - 1, p)];
        ++count;
      }
    body[static_cast<size_t>(f)] = body[static_cast<size_t>(f - 1)] + (count > 0 ? math::Vec3(sum / count) : math::Vec3::Zero());
  }
  const double fps = keypoints::sample_fps(clip.times_s, clip.fps);
  const int short_frames = static_cast<int>(std::lround(params.short_gap_s * fps));
  const int blend_frames = static_cast<int>(std::lround(params.blend_s * fps));
  auto carried = [&](int from, int f, int p) {
    return math::Vec3(clip.positions[at(from, p)] + (body[static_cast<size_t>(f)] - body[static_cast<size_t>(from)]));
  };
  for (int p = 0; p < n; ++p) {
    int f = 0;
    while (f < frames) {
      if (present(f, p)) { ++f; continue; }
      const int begin = f;
      while (f < frames && !present(f, p)) ++f;
      const int end = f;  // gap is [begin, end)
      const int before = begin - 1, after = end < frames ? end : -1;
      const int length = end - begin;
      if (before < 0 && after < 0) break;  // never present: leave it
      if (before >= 0 && after >= 0 && length <= short_frames) {
        for (int g = begin; g < end; ++g) {
          const double u = static_cast<double>(g - before) / static_cast<double>(after - before);
          clip.positions[at(g, p)] = clip.positions[at(before, p)] +
                                     u * (clip.positions[at(after, p)] - clip.positions[at(before, p)]);
          clip.confidence[at(g, p)] = params.filled_confidence;
          ++report.filled;
        }
        continue;
      }
      const int from = before >= 0 ? before : after;
      for (int g = begin; g < end; ++g) {
        clip.positions[at(g, p)] = carried(from, g, p);
        clip.confidence[at(g, p)] = params.held_confidence;
        ++report.held;
      }
      if (before >= 0 && after >= 0) {
        const int nb = std::min(length, blend_frames);
        for (int k = 0; k < nb && after + k < frames && present(after + k, p); ++k) {
          const int g = after + k;
          const math::Vec3 held = carried(before, g, p);
          const double u = static_cast<double>(k + 1) / static_cast<double>(nb + 1);
          clip.positions[at(g, p)] = held + u * (clip.positions[at(g, p)] - held);
        }
      }
    }
  }
  return report;
}

Result<OutlierReport> clean_outliers(keypoints::KeypointClip& clip, const OutlierParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  OutlierFilter pass(clip.names, params, /*hold_gaps=*/false);
  const size_t n = static_cast<size_t>(clip.point_count());
  for (int f = 0; f < clip.frame_count(); ++f) {
    const size_t base = static_cast<size_t>(f) * n;
    pass.process(clip.times_s[static_cast<size_t>(f)], std::span(clip.positions).subspan(base, n),
                 std::span(clip.confidence).subspan(base, n));
  }
  OutlierReport report = pass.report();
  auto filled = fill_gaps(clip, params);
  if (!filled) return filled.error();
  report += *filled;
  return report;
}

}  // namespace keyrig::filter
