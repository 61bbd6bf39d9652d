#include "keyrig/render/render.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <stb_easy_font.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>

#include "keyrig/io/file.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::render {

namespace {

using math::Vec3;
using math::Vec3f;

void extend(Framing& b, const Vec3& p) {
  b.min = b.min.cwiseMin(p);
  b.max = b.max.cwiseMax(p);
}

// Skinned positions and normals of one mesh (normals computed from the triangles when the
// mesh has none).
void skin_positions(const skin::SkinnedMesh& mesh, std::span<const math::Mat4f> skin_mats,
                    std::vector<Vec3f>& pos, std::vector<Vec3f>& nrm) {
  pos.assign(mesh.positions.size(), Vec3f::Zero());
  const bool has_normals = mesh.normals.size() == mesh.positions.size();
  nrm.assign(has_normals ? mesh.normals.size() : 0, Vec3f::Zero());
  skin::skin_mesh(mesh, skin_mats, pos, nrm);
  if (has_normals) return;
  nrm.assign(pos.size(), Vec3f::Zero());
  const size_t tri = mesh.indices.empty() ? pos.size() / 3 : mesh.indices.size() / 3;
  for (size_t t = 0; t < tri; ++t) {
    const std::uint32_t a = mesh.indices.empty() ? std::uint32_t(3 * t) : mesh.indices[3 * t];
    const std::uint32_t b =
        mesh.indices.empty() ? std::uint32_t(3 * t + 1) : mesh.indices[3 * t + 1];
    const std::uint32_t c =
        mesh.indices.empty() ? std::uint32_t(3 * t + 2) : mesh.indices[3 * t + 2];
    if (a >= pos.size() || b >= pos.size() || c >= pos.size()) continue;
    const Vec3f n = (pos[b] - pos[a]).cross(pos[c] - pos[a]);
    nrm[a] += n, nrm[b] += n, nrm[c] += n;
  }
  for (auto& n : nrm)
    if (n.norm() > 0) n.normalize();
}

// The orthographic view volume: x and y ranges, the box with a margin at the image's aspect.
struct View {
  double left, right, bottom, top;
};
View view_of(const Framing& framing, int width, int height) {
  const Vec3 centre = 0.5 * (framing.min + framing.max);
  const Vec3 size = (framing.max - framing.min).cwiseMax(Vec3::Constant(1e-3));
  const double aspect = double(width) / double(height);
  double half_h = 0.5 * size.y() * 1.06, half_w = 0.5 * size.x() * 1.06;
  if (half_w / half_h > aspect)
    half_h = half_w / aspect;
  else
    half_w = half_h * aspect;
  return {centre.x() - half_w, centre.x() + half_w, centre.y() - half_h, centre.y() + half_h};
}

}  // namespace

math::Vec2 pixel_of(const Framing& framing, int width, int height, const Vec3& p) {
  const View v = view_of(framing, width, height);
  return {(p.x() - v.left) / (v.right - v.left) * width,
          (v.top - p.y()) / (v.top - v.bottom) * height};
}

Framing frame_bounds(const skeleton::Skeleton& skel, std::span<const skin::SkinnedMesh> meshes,
                     std::span<const skeleton::Pose> poses, std::span<const Vec3> keypoints) {
  Framing b{Vec3::Constant(std::numeric_limits<double>::infinity()),
            Vec3::Constant(-std::numeric_limits<double>::infinity())};
  std::vector<math::Mat4> world(static_cast<size_t>(skel.joint_count()));
  std::vector<math::Mat4f> skin_mats(world.size());
  std::vector<Vec3f> pos, nrm;
  for (const auto& pose : poses) {
    skeleton::compute_world(skel, pose.local, world);
    bool any_vertex = false;
    if (!meshes.empty()) {
      skin::skinning_matrices(skel, world, skin_mats);
      for (const auto& m : meshes) {
        pos.assign(m.positions.size(), Vec3f::Zero());
        skin::skin_mesh(m, skin_mats, pos, {});
        for (const auto& p : pos) extend(b, p.cast<double>()), any_vertex = true;
      }
    }
    if (!any_vertex)
      for (int j = 0; j < skel.joint_count(); ++j) {
        extend(b, math::translation_of(world[static_cast<size_t>(j)]));
        extend(b, math::transform_point(world[static_cast<size_t>(j)], skel.tail_local(j)));
      }
  }
  for (const auto& k : keypoints)
    if (k.allFinite()) extend(b, k);
  if (!b.min.allFinite() || !b.max.allFinite()) b = Framing{};
  return b;
}

struct OffscreenRenderer::Impl {
  OSMesaContext ctx = nullptr;
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  ~Impl() {
    if (ctx) OSMesaDestroyContext(ctx);
  }
};

namespace {

// The finished frame as top-to-bottom RGB (OSMesa's buffer has row 0 at the bottom).
Image read_back(int width, int height, const std::vector<std::uint8_t>& rgba) {
  Image out;
  out.width = width;
  out.height = height;
  out.rgb.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t s = (static_cast<size_t>(height - 1 - y) * static_cast<size_t>(width) +
                        static_cast<size_t>(x)) *
                       4;
      const size_t d =
          (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3;
      out.rgb[d] = rgba[s], out.rgb[d + 1] = rgba[s + 1], out.rgb[d + 2] = rgba[s + 2];
    }
  return out;
}

}  // namespace

OffscreenRenderer::OffscreenRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OffscreenRenderer::OffscreenRenderer(OffscreenRenderer&&) noexcept = default;
OffscreenRenderer& OffscreenRenderer::operator=(OffscreenRenderer&&) noexcept = default;
OffscreenRenderer::~OffscreenRenderer() = default;

Result<OffscreenRenderer> OffscreenRenderer::create(int width, int height) {
  if (width < 16 || height < 16 || width > 4096 || height > 4096)
    return make_error(ErrorCode::InvalidArgument,
                      "image size must be 16..4096 pixels, got " + std::to_string(width) + "x" +
                          std::to_string(height),
                      "render size");
  auto impl = std::make_unique<Impl>();
  impl->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!impl->ctx)
    return make_error(ErrorCode::Unsupported, "OSMesa could not create an OpenGL context",
                      "render");
  impl->width = width;
  impl->height = height;
  impl->rgba.assign(static_cast<size_t>(width) * static_cast<size_t>(height) * 4, 0);
  return OffscreenRenderer(std::move(impl));
}

Image OffscreenRenderer::render(const Scene& scene, const Framing& framing) {
  assert(scene.skeleton && scene.pose);
  const skeleton::Skeleton& skel = *scene.skeleton;
  assert(static_cast<int>(scene.pose->local.size()) == skel.joint_count());
  assert(scene.keypoint_confidence.empty() ||
         scene.keypoint_confidence.size() == scene.keypoints.size());
  Impl& im = *impl_;
  OSMesaMakeCurrent(im.ctx, im.rgba.data(), GL_UNSIGNED_BYTE, im.width, im.height);
  glViewport(0, 0, im.width, im.height);
  glClearColor(kBackground[0] / 255.f, kBackground[1] / 255.f, kBackground[2] / 255.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  // Orthographic camera on +Z looking at −Z, +Y up; the box fills the view with a margin at the
  // image's aspect ratio.
  const View view = view_of(framing, im.width, im.height);
  const double depth = std::max((framing.max - framing.min).norm(), 1e-3);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(view.left, view.right, view.bottom, view.top, 0.0, 4.0 * depth);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glTranslated(0.0, 0.0, -(framing.max.z() + depth));  // the eye sits in front of the box (+Z)

  std::vector<math::Mat4> world(static_cast<size_t>(skel.joint_count()));
  skeleton::compute_world(skel, scene.pose->local, world);

  // Mesh, lit.
  if (!scene.meshes.empty()) {
    std::vector<math::Mat4f> skin_mats(world.size());
    skin::skinning_matrices(skel, world, skin_mats);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_NORMALIZE);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);  // some models' winding or normals are flipped
    const GLfloat light_dir[4] = {-0.35f, 0.5f, 1.0f, 0.0f};  // towards the light, eye space
    const GLfloat diffuse[4] = {0.8f, 0.8f, 0.8f, 1.f}, ambient[4] = {0.3f, 0.3f, 0.3f, 1.f};
    glLightfv(GL_LIGHT0, GL_POSITION, light_dir);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
    glLightfv(GL_LIGHT0, GL_AMBIENT, ambient);
    const GLfloat material[4] = {0.85f, 0.83f, 0.80f, 1.f};
    glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE, material);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    std::vector<Vec3f> pos, nrm;
    for (const auto& m : scene.meshes) {
      if (m.positions.empty()) continue;
      skin_positions(m, skin_mats, pos, nrm);
      glVertexPointer(3, GL_FLOAT, sizeof(Vec3f), pos.data());
      glNormalPointer(GL_FLOAT, sizeof(Vec3f), nrm.data());
      if (m.indices.empty())
        glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(pos.size() / 3 * 3));
      else
        glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(m.indices.size() / 3 * 3),
                       GL_UNSIGNED_INT, m.indices.data());
    }
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisable(GL_LIGHTING);
  }

  // Skeleton and keypoints on top.
  glDisable(GL_DEPTH_TEST);
  if (scene.draw_skeleton) {
    glLineWidth(std::max(1.f, float(im.height) / 320.f));
    glColor3ub(kBoneColour[0], kBoneColour[1], kBoneColour[2]);
    glBegin(GL_LINES);
    for (int j = 0; j < skel.joint_count(); ++j) {
      const Vec3 a = math::translation_of(world[static_cast<size_t>(j)]);
      const int p = skel.parent(j);
      const Vec3 b =
          p >= 0 ? math::translation_of(world[static_cast<size_t>(p)])
                 : Vec3(math::transform_point(world[static_cast<size_t>(j)], skel.tail_local(j)));
      if (p < 0 && !skel.children(j).empty()) continue;
      glVertex3d(a.x(), a.y(), a.z());
      glVertex3d(b.x(), b.y(), b.z());
    }
    glEnd();
    glPointSize(std::max(2.f, float(im.height) / 160.f));
    glColor3ub(60, 40, 20);
    glBegin(GL_POINTS);
    for (int j = 0; j < skel.joint_count(); ++j) {
      const Vec3 a = math::translation_of(world[static_cast<size_t>(j)]);
      glVertex3d(a.x(), a.y(), a.z());
    }
    glEnd();
  }
  if (!scene.keypoints.empty()) {
    glPointSize(std::max(3.f, float(im.height) / 90.f));
    glBegin(GL_POINTS);
    for (size_t i = 0; i < scene.keypoints.size(); ++i) {
      const Vec3& k = scene.keypoints[i];
      if (!k.allFinite()) continue;
      const bool low =
          !scene.keypoint_confidence.empty() && scene.keypoint_confidence[i] < scene.min_confidence;
      if (low)
        glColor3ub(150, 150, 150);
      else
        glColor3ub(kKeypointColour[0], kKeypointColour[1], kKeypointColour[2]);
      glVertex3d(k.x(), k.y(), k.z());
    }
    glEnd();
  }
  if (!scene.label.empty()) {
    // stb_easy_font: quads in pixel units, y down; drawn with a pixel-space projection.
    static char buffer[64000];
    const int quads = stb_easy_font_print(0, 0, const_cast<char*>(scene.label.c_str()), nullptr,
                                          buffer, sizeof buffer);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    const double scale = std::max(1.0, double(im.height) / 240.0);
    glOrtho(0, im.width / scale, im.height / scale, 0, -1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glTranslated(4, 4, 0);
    glColor3ub(20, 20, 20);
    glEnableClientState(GL_VERTEX_ARRAY);
    glVertexPointer(2, GL_FLOAT, 16, buffer);
    for (int q = 0; q < quads; ++q) glDrawArrays(GL_TRIANGLE_FAN, q * 4, 4);
    glDisableClientState(GL_VERTEX_ARRAY);
  }
  glFinish();

  return read_back(im.width, im.height, im.rgba);
}

namespace {

void text(const std::string& str, double x, double y, double scale,
          std::array<std::uint8_t, 3> colour) {
  static char buffer[64000];
  const int quads =
      stb_easy_font_print(0, 0, const_cast<char*>(str.c_str()), nullptr, buffer, sizeof buffer);
  glPushMatrix();
  glTranslated(x, y, 0);
  glScaled(scale, scale, 1);
  glColor3ub(colour[0], colour[1], colour[2]);
  glEnableClientState(GL_VERTEX_ARRAY);
  glVertexPointer(2, GL_FLOAT, 16, buffer);
  for (int q = 0; q < quads; ++q) glDrawArrays(GL_TRIANGLE_FAN, q * 4, 4);
  glDisableClientState(GL_VERTEX_ARRAY);
  glPopMatrix();
}

double text_width(const std::string& str, double scale) {
  return scale * stb_easy_font_width(const_cast<char*>(str.c_str()));
}

double nice_step(double range, int ticks) {
  const double raw = range / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string number(double v, double step) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", step >= 1 ? 0 : (step >= 0.1 ? 1 : (step >= 0.01 ? 2 : 3)), v);
  return b;
}

}  // namespace

Image OffscreenRenderer::chart(const std::vector<double>& times_s,
                               std::span<const ChartPanel> panels) {
  Impl& im = *impl_;
  OSMesaMakeCurrent(im.ctx, im.rgba.data(), GL_UNSIGNED_BYTE, im.width, im.height);
  glViewport(0, 0, im.width, im.height);
  glClearColor(1.f, 1.f, 1.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_LIGHTING);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, im.width, im.height, 0, -1, 1);  // pixels, y down
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  const double W = im.width, H = im.height, ts = std::max(1.0, H / 360.0);
  const double left = 60 * ts, right = 12 * ts, top = 24 * ts, gap = 34 * ts, bottom = 30 * ts;
  const double n = std::max<double>(1, double(panels.size()));
  const double ph = (H - top - bottom - gap * (n - 1)) / n, pw = W - left - right;
  const double t0 = times_s.empty() ? 0.0 : times_s.front();
  const double t1 = times_s.empty() ? 1.0 : std::max(times_s.back(), t0 + 1e-9);
  const std::array<std::uint8_t, 3> ink{30, 30, 30}, grid{221, 221, 221};
  for (size_t k = 0; k < panels.size(); ++k) {
    const ChartPanel& p = panels[k];
    const double y0 = top + double(k) * (ph + gap);
    std::vector<double> all;
    for (const auto& sr : p.series)
      for (double v : *sr.values)
        if (std::isfinite(v)) all.push_back(v);
    std::sort(all.begin(), all.end());
    const double vmax =
        all.empty() ? 1.0
                    : std::max(1e-6, 1.1 * all[static_cast<size_t>(0.99 * double(all.size() - 1))]);
    auto X = [&](double t) { return left + (t - t0) / (t1 - t0) * pw; };
    auto Y = [&](double v) { return y0 + ph - std::min(v, vmax) / vmax * ph; };
    text(p.title, left, y0 - 12 * ts, ts, ink);
    const double vstep = nice_step(vmax, 5);
    glLineWidth(1.f);
    for (double v = 0; v <= vmax + 1e-12; v += vstep) {
      glColor3ub(grid[0], grid[1], grid[2]);
      glBegin(GL_LINES);
      glVertex2d(left, Y(v));
      glVertex2d(left + pw, Y(v));
      glEnd();
      const std::string lab = number(v, vstep);
      text(lab, left - 4 * ts - text_width(lab, ts), Y(v) - 3 * ts, ts, ink);
    }
    const double tstep = nice_step(t1 - t0, 10);
    for (double t = std::ceil(t0 / tstep) * tstep; t <= t1 + 1e-9; t += tstep) {
      const std::string lab = number(t, tstep);
      text(lab, X(t) - 0.5 * text_width(lab, ts), y0 + ph + 4 * ts, ts, ink);
    }
    text(p.unit, 4 * ts, y0 + ph / 2, ts, ink);
    glColor3ub(ink[0], ink[1], ink[2]);
    glBegin(GL_LINE_LOOP);
    glVertex2d(left, y0);
    glVertex2d(left + pw, y0);
    glVertex2d(left + pw, y0 + ph);
    glVertex2d(left, y0 + ph);
    glEnd();
    double lx = left + pw - 8 * ts;
    glLineWidth(float(std::max(1.0, ts)));
    for (auto sr = p.series.rbegin(); sr != p.series.rend(); ++sr) {
      glColor3ub(sr->colour[0], sr->colour[1], sr->colour[2]);
      bool open = false;
      for (size_t i = 0; i < times_s.size() && i < sr->values->size(); ++i) {
        const double v = (*sr->values)[i];
        if (!std::isfinite(v)) {
          if (open) glEnd();
          open = false;
          continue;
        }
        if (!open) glBegin(GL_LINE_STRIP);
        open = true;
        glVertex2d(X(times_s[i]), Y(v));
      }
      if (open) glEnd();
      lx -= text_width(sr->label, ts) + 24 * ts;
      glBegin(GL_LINES);
      glVertex2d(lx, y0 + 10 * ts);
      glVertex2d(lx + 16 * ts, y0 + 10 * ts);
      glEnd();
      text(sr->label, lx + 20 * ts, y0 + 7 * ts, ts, ink);
    }
  }
  text("time (s)", left + pw / 2 - text_width("time (s)", ts) / 2, H - 12 * ts, ts, ink);
  glFinish();
  return read_back(im.width, im.height, im.rgba);
}

SheetGrid sheet_grid(int count, int columns) {
  if (count <= 0) return {};
  const int cols = columns > 0 ? std::min(columns, count) : static_cast<int>(std::ceil(std::sqrt(double(count))));
  return {cols, (count + cols - 1) / cols};
}

Image contact_sheet(std::span<const Image> images, int columns) {
  Image sheet;
  if (images.empty()) return sheet;
  const int n = static_cast<int>(images.size());
  const auto [cols, rows] = sheet_grid(n, columns);
  const int w = images[0].width, h = images[0].height;
  sheet.width = cols * w;
  sheet.height = rows * h;
  sheet.rgb.resize(static_cast<size_t>(sheet.width) * static_cast<size_t>(sheet.height) * 3);
  for (size_t i = 0; i < sheet.rgb.size(); i += 3)
    sheet.rgb[i] = kBackground[0], sheet.rgb[i + 1] = kBackground[1],
    sheet.rgb[i + 2] = kBackground[2];
  for (int i = 0; i < n; ++i) {
    const Image& im = images[static_cast<size_t>(i)];
    assert(im.width == w && im.height == h);
    const int ox = (i % cols) * w, oy = (i / cols) * h;
    for (int y = 0; y < h; ++y)
      std::copy_n(
          im.rgb.begin() + static_cast<long>(static_cast<size_t>(y) * static_cast<size_t>(w) * 3),
          static_cast<long>(w) * 3,
          sheet.rgb.begin() +
              static_cast<long>((static_cast<size_t>(oy + y) * static_cast<size_t>(sheet.width) +
                                 static_cast<size_t>(ox)) *
                                3));
  }
  return sheet;
}

Status write_png(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != size_t(image.width) * size_t(image.height) * 3)
    return make_error(ErrorCode::InvalidArgument, "empty or inconsistent image", path);
  std::vector<std::byte> bytes;
  auto sink = [](void* ctx, void* data, int size) {
    auto* out = static_cast<std::vector<std::byte>*>(ctx);
    const auto* b = static_cast<const std::byte*>(data);
    out->insert(out->end(), b, b + size);
  };
  if (!stbi_write_png_to_func(sink, &bytes, image.width, image.height, 3, image.rgb.data(),
                              image.width * 3))
    return make_error(ErrorCode::Io, "PNG encoding failed", path);
  return io::write_file_atomic(path, bytes);
}

}  // namespace keyrig::render
