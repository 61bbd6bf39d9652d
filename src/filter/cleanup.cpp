#include "keyrig/filter/cleanup.hpp"

#include <cmath>

#include "keyrig/keypoints/frame_rate.hpp"

namespace keyrig::filter {

std::string_view filter_mode_id(FilterMode mode) {
  switch (mode) {
    case FilterMode::None: return "none";
    case FilterMode::Stream: return "stream";
    case FilterMode::Offline: return "offline";
  }
  return "none";
}

std::optional<FilterMode> filter_mode_from_id(std::string_view id) {
  if (id == "none") return FilterMode::None;
  if (id == "stream") return FilterMode::Stream;
  if (id == "offline") return FilterMode::Offline;
  return std::nullopt;
}

Status CleanupParams::validate() const {
  KEYRIG_TRY_STATUS(outliers.validate());
  if (stream_smoother != StreamSmoother::Kalman && stream_smoother != StreamSmoother::OneEuro &&
      stream_smoother != StreamSmoother::Fir)
    return make_error(ErrorCode::InvalidArgument, "CleanupParams::stream_smoother: unknown smoother");
  KEYRIG_TRY_STATUS(kalman.validate());
  KEYRIG_TRY_STATUS(fir.validate());
  KEYRIG_TRY_STATUS(one_euro.validate());
  return zero_phase.validate();
}

std::string CleanupReport::summary() const {
  if (mode == FilterMode::None) return "no cleaning (--filter none)";
  const OutlierReport& o = outliers;
  std::string s = std::string(filter_mode_id(mode)) + " cleaning: " + std::to_string(o.swaps_repaired) +
                  " left/right swaps repaired, " + std::to_string(o.gated) + " teleporting points gated, " +
                  std::to_string(o.filled) + " missing points interpolated, " + std::to_string(o.held) + " held; ";
  if (mode == FilterMode::Stream)
    s += smoother == StreamSmoother::Kalman ? "Kalman smoothing"
         : smoother == StreamSmoother::Fir  ? "designed FIR smoothing"
                                            : "One Euro smoothing";
  else
    s += "zero-phase smoothing";
  s += " at " + std::to_string(static_cast<long>(std::lround(fps))) + " fps";
  return s;
}

StreamCleanup::StreamCleanup(const std::vector<std::string>& point_names, double frame_time_s, const CleanupParams& params)
    : outliers_(point_names, params.outliers, /*hold_gaps=*/true) {
  if (params.stream_smoother == StreamSmoother::OneEuro) {
    one_euro_.emplace(point_names, params.one_euro);
    one_euro_->set_min_confidence(params.outliers.min_confidence);
  } else {
    // Designed only for Fir; without a frame time it is the Kalman filter alone.
    fir_.emplace(point_names, params.stream_smoother == StreamSmoother::Fir ? frame_time_s : 0.0, params.kalman, params.fir);
    fir_->set_min_confidence(params.outliers.min_confidence);
  }
}

void StreamCleanup::process(double t_s, std::span<math::Vec3> points, std::span<float> confidence) {
  outliers_.process(t_s, points, confidence);
  if (one_euro_)
    one_euro_->filter(t_s, points, confidence);
  else
    fir_->filter(t_s, points, confidence);
}

void StreamCleanup::reset() {
  outliers_.reset();
  if (one_euro_) one_euro_->reset();
  if (fir_) fir_->reset();
}

Result<CleanupReport> cleanup_clip(keypoints::KeypointClip& clip, FilterMode mode, const CleanupParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  CleanupReport report;
  report.mode = mode;
  report.fps = mode == FilterMode::Stream ? keypoints::nominal_fps(clip) : keypoints::sample_fps(clip.times_s, clip.fps);
  report.smoother = params.stream_smoother;
  if (mode == FilterMode::None) return report;
  if (mode == FilterMode::Offline) {
    auto o = clean_outliers(clip, params.outliers);
    if (!o) return o.error();
    report.outliers = *o;
    KEYRIG_TRY_STATUS(smooth_clip_zero_phase(clip, params.zero_phase));
    return report;
  }
  StreamCleanup stream(clip.names, keypoints::nominal_frame_time_s(clip), params);
  const size_t n = static_cast<size_t>(clip.point_count());
  for (int f = 0; f < clip.frame_count(); ++f) {
    const size_t base = static_cast<size_t>(f) * n;
    stream.process(clip.times_s[static_cast<size_t>(f)], std::span(clip.positions).subspan(base, n),
                   std::span(clip.confidence).subspan(base, n));
  }
  report.outliers = stream.report();
  return report;
}

}  // namespace keyrig::filter
