// keyrig/render/render.hpp — offscreen pictures of a posed, skinned rig with its skeleton and
// keypoints on top, through Mesa's OSMesa software OpenGL (no window, no GPU), for `keyrig
// render` and for people who want to see a result without opening Blender.
//
// Camera (fixed, documented): orthographic, looking from +Z toward −Z with +Y up, so image right
// is world +X — a character facing +Z (towards the camera) shows its own left side on the image's
// right. The view frames `Framing` (world metres) with a 6 % margin, keeping its aspect ratio.
// Drawing: the skinned mesh (skin/lbs.hpp on the CPU) lit by one directional light from the
// camera's upper left, in light grey; skeleton lines (joint to parent) in orange; joints as dark
// dots; keypoints as magenta dots (grey when below the confidence threshold), all on top of the
// mesh. Background light blue-grey. Images are RGB8, row 0 at the top.
// Frames and units: keyrig's internal frame (metres, +Y up); poses are parent_from_joint.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/skin/lbs.hpp"

namespace keyrig::render {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3, row 0 at the top
  std::array<std::uint8_t, 3> pixel(int x, int y) const {
    const size_t i =
        (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// The colours drawn (RGB8), so that tests and users can find them in a picture.
inline constexpr std::array<std::uint8_t, 3> kBackground{222, 228, 236};
inline constexpr std::array<std::uint8_t, 3> kKeypointColour{230, 20, 200};
inline constexpr std::array<std::uint8_t, 3> kBoneColour{255, 140, 0};

// A world-space box the camera frames (x and y are used; z only to place the clip planes).
struct Framing {
  math::Vec3 min = math::Vec3::Constant(-1.0), max = math::Vec3::Constant(1.0);
};

// The box around the skinned mesh (or, without meshes, the joints and bone tails) in every pose
// given, and the keypoints. Allocates.
Framing frame_bounds(const skeleton::Skeleton& skel, std::span<const skin::SkinnedMesh> meshes,
                     std::span<const skeleton::Pose> poses,
                     std::span<const math::Vec3> keypoints = {});

// Where the camera puts world point `p` in a width × height picture framing `framing`: pixel
// coordinates (x right, y down, (0, 0) the top-left corner of the top-left pixel).
math::Vec2 pixel_of(const Framing& framing, int width, int height, const math::Vec3& p);

struct Scene {
  const skeleton::Skeleton* skeleton = nullptr;  // required
  std::span<const skin::SkinnedMesh> meshes;     // may be empty (a BVH rig): skeleton only
  const skeleton::Pose* pose = nullptr;          // required, joint_count transforms
  std::span<const math::Vec3> keypoints;         // world metres (already scaled to the rig)
  std::span<const float> keypoint_confidence;    // empty or one per keypoint
  double min_confidence = 0.5;
  bool draw_skeleton = true;
  std::string label;  // drawn at the top left when not empty
};

// An OSMesa context with its colour and depth buffers; one per thread. Not copyable.
class OffscreenRenderer {
 public:
  // Errors: InvalidArgument (width/height outside 16..4096), Unsupported (OSMesa could not make a
  // context).
  static Result<OffscreenRenderer> create(int width, int height);
  OffscreenRenderer(OffscreenRenderer&&) noexcept;
  OffscreenRenderer& operator=(OffscreenRenderer&&) noexcept;
  ~OffscreenRenderer();

  // Renders one picture. Preconditions (asserted): scene.skeleton and scene.pose set, pose size
  // equals joint_count, confidence empty or matching keypoints. Allocates the image.
  Image render(const Scene& scene, const Framing& framing);

  // A line chart: panels stacked top to bottom, each with a title, a value axis from 0 to its
  // series' 99th percentile (larger values drawn at the top edge), grid lines with labels, a
  // legend, and one polyline per series against `times_s` (NaN leaves a gap). The picture is the
  // renderer's size. Allocates the image.
  struct ChartSeries {
    const std::vector<double>* values = nullptr;  // one per time
    std::array<std::uint8_t, 3> colour{0, 0, 0};
    std::string label;
  };
  struct ChartPanel {
    std::string title, unit;
    std::vector<ChartSeries> series;
  };
  Image chart(const std::vector<double>& times_s, std::span<const ChartPanel> panels);

 private:
  struct Impl;
  explicit OffscreenRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The grid contact_sheet lays `count` images out in: `columns` (0: ⌈√count⌉, at most count)
// columns and as many rows as they need (the last may be part empty). {0, 0} for no images.
struct SheetGrid {
  int columns = 0, rows = 0;
};
SheetGrid sheet_grid(int count, int columns = 0);

// Tiles `images` (all the same size, asserted) in sheet_grid(n, columns) on a background, left to
// right, top to bottom.
Image contact_sheet(std::span<const Image> images, int columns = 0);

// PNG encoding (stb_image_write) and an atomic write (io::write_file_atomic).
// Errors: Io naming `path`; InvalidArgument for an empty image.
Status write_png(const std::string& path, const Image& image);

}  // namespace keyrig::render
