#include <algorithm>

#include <nlohmann/json.hpp>

#include "keyrig/io/file.hpp"
#include "keyrig/io/joint_map_io.hpp"

namespace keyrig::io {

namespace {

using nlohmann::json;
using keypoints::BodyAxis;

constexpr size_t kMaxClusterMarkers = 64;  // 2016 marker pairs

constexpr std::pair<BodyAxis, const char*> kAxes[] = {
    {BodyAxis::Left, "left"}, {BodyAxis::Right, "right"},     {BodyAxis::Up, "up"},
    {BodyAxis::Down, "down"}, {BodyAxis::Forward, "forward"}, {BodyAxis::Backward, "backward"}};

struct Reader {
  std::string name;

  Error fail(const std::string& ptr, const std::string& msg) const {
    return make_error(ErrorCode::Format, msg, name + ": " + (ptr.empty() ? "/" : ptr));
  }

  Result<keypoints::PointExpr> point(const json& j, const std::string& ptr) const {
    keypoints::PointExpr e;
    if (j.is_string()) {
      e.mean_of.push_back(j.get<std::string>());
      return e;
    }
    if (j.is_array() && !j.empty()) {
      for (size_t i = 0; i < j.size(); ++i) {
        if (!j[i].is_string()) return fail(ptr + "/" + std::to_string(i), "expected a point name (string)");
        e.mean_of.push_back(j[i].get<std::string>());
      }
      return e;
    }
    return fail(ptr, "expected a point name or a non-empty array of point names");
  }

  static void split_tail(const std::string& s, std::string& joint, bool& tail) {
    const std::string suffix = "@tail";
    tail = s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
    joint = tail ? s.substr(0, s.size() - suffix.size()) : s;
  }

  Result<BodyAxis> axis(const json& j, const std::string& ptr) const {
    if (j.is_string())
      for (const auto& [a, n] : kAxes)
        if (j.get<std::string>() == n) return a;
    return fail(ptr, "expected one of left, right, up, down, forward, backward");
  }

  Result<keypoints::Reference> ref(const json& j, const std::string& ptr) const {
    if (!j.is_object()) return fail(ptr, "expected a reference object with \"rig\" and \"points\"");
    keypoints::Reference r;
    if (!j.contains("rig")) return fail(ptr, "reference has no \"rig\"");
    if (!j.contains("points")) return fail(ptr, "reference has no \"points\"");
    const json& rig = j["rig"];
    const std::string rptr = ptr + "/rig";
    if (rig.is_array()) {
      if (rig.size() != 2 || !rig[0].is_string() || !rig[1].is_string())
        return fail(rptr, "expected [\"FromJoint\", \"ToJoint\"] (\"Name@tail\" for a bone end)");
      split_tail(rig[0].get<std::string>(), r.rig.from, r.rig.from_tail);
      split_tail(rig[1].get<std::string>(), r.rig.to, r.rig.to_tail);
    } else if (rig.is_object() && rig.contains("axis")) {
      r.rig.kind = keypoints::RigVector::Kind::BodyAxis;
      auto a = axis(rig["axis"], rptr + "/axis");
      if (!a) return a.error();
      r.rig.axis = *a;
    } else if (rig.is_object() && rig.contains("bend")) {
      r.rig.kind = keypoints::RigVector::Kind::Bend;
      const json& b = rig["bend"];
      if (!b.is_array() || b.size() != 2 || !b[0].is_string() || !b[1].is_string())
        return fail(rptr + "/bend", "expected [\"UpperJoint\", \"LowerJoint\"]");
      r.rig.from = b[0].get<std::string>();
      r.rig.to = b[1].get<std::string>();
      if (!rig.contains("toward")) return fail(rptr, "a bend needs \"toward\" (the axis the hinge bends toward)");
      auto a = axis(rig["toward"], rptr + "/toward");
      if (!a) return a.error();
      r.rig.axis = *a;
      if (rig.contains("free_twist_from_deg")) {
        const json& t = rig["free_twist_from_deg"];
        if (!t.is_number() || !(t.get<double>() >= 0.0 && t.get<double>() <= 180.0))
          return fail(rptr + "/free_twist_from_deg", "expected a bend in degrees, in [0, 180]");
        r.rig.free_twist_from_deg = t.get<double>();
      }
    } else if (rig.is_object() && rig.contains("direction")) {
      r.rig.kind = keypoints::RigVector::Kind::Direction;
      const json& d = rig["direction"];
      if (!d.is_array() || d.size() != 3 || !d[0].is_number() || !d[1].is_number() || !d[2].is_number())
        return fail(rptr + "/direction", "expected [x, y, z] (a rest world direction)");
      r.rig.direction = math::Vec3(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
      if (!r.rig.direction.allFinite() || r.rig.direction.norm() < 1e-12)
        return fail(rptr + "/direction", "expected a finite, non-zero direction");
    } else {
      return fail(rptr, "expected [\"From\", \"To\"], {\"axis\": ...}, {\"bend\": [...], \"toward\": ...} or "
                        "{\"direction\": [x, y, z]}");
    }
    const json& pts = j["points"];
    const std::string pptr = ptr + "/points";
    if (pts.is_array()) {
      if (pts.size() != 2) return fail(pptr, "expected [from, to]");
      auto f = point(pts[0], pptr + "/0");
      if (!f) return f.error();
      auto t = point(pts[1], pptr + "/1");
      if (!t) return t.error();
      r.points.from = *f;
      r.points.to = *t;
    } else if (pts.is_object() && pts.contains("bend")) {
      const json& b = pts["bend"];
      if (!b.is_array() || b.size() != 3) return fail(pptr + "/bend", "expected three points [a, b, c]");
      r.points.kind = keypoints::PointVector::Kind::Bend;
      auto a = point(b[0], pptr + "/bend/0");
      if (!a) return a.error();
      auto bb = point(b[1], pptr + "/bend/1");
      if (!bb) return bb.error();
      auto c = point(b[2], pptr + "/bend/2");
      if (!c) return c.error();
      r.points.a = *a;
      r.points.b = *bb;
      r.points.c = *c;
    } else {
      return fail(pptr, "expected [from, to] or {\"bend\": [a, b, c]}");
    }
    if (j.contains("weight")) {
      if (!j["weight"].is_number() || !(j["weight"].get<double>() >= 0.0) || !std::isfinite(j["weight"].get<double>()))
        return fail(ptr + "/weight", "weight must be a finite number >= 0");
      r.weight = j["weight"].get<double>();
    }
    return r;
  }

  Result<keypoints::JointMap> read(const json& doc) const {
    if (!doc.is_object()) return fail("", "expected a JSON object (a keyrig map)");
    if (!doc.contains("format") || doc["format"] != "keyrig.map")
      return fail("/format", "expected \"format\": \"keyrig.map\"");
    if (!doc.contains("version") || doc["version"] != 1) return fail("/version", "expected \"version\": 1");
    keypoints::JointMap map;
    map.source = name;
    if (doc.contains("root")) {
      if (!doc["root"].is_string()) return fail("/root", "expected a joint name");
      map.root = doc["root"].get<std::string>();
    }
    if (doc.contains("root_point_on_rig")) {
      const json& r = doc["root_point_on_rig"];
      if (!r.is_array()) return fail("/root_point_on_rig", "expected an array of joint names");
      for (size_t i = 0; i < r.size(); ++i) {
        if (!r[i].is_string()) return fail("/root_point_on_rig/" + std::to_string(i), "expected a joint name");
        map.root_point_on_rig.push_back(r[i].get<std::string>());
      }
    }
    if (doc.contains("scale_chains")) {
      const json& r = doc["scale_chains"];
      if (!r.is_array()) return fail("/scale_chains", "expected an array of {\"rig_length\": metres, \"points\": [...]}");
      for (size_t i = 0; i < r.size(); ++i) {
        const std::string ptr = "/scale_chains/" + std::to_string(i);
        if (!r[i].is_object() || !r[i].contains("rig_length") || !r[i]["rig_length"].is_number() ||
            !r[i].contains("points") || !r[i]["points"].is_array())
          return fail(ptr, "expected {\"rig_length\": metres, \"points\": [two or more points]}");
        keypoints::JointMap::ScaleChain sc;
        sc.rig_length = r[i]["rig_length"].get<double>();
        if (!(sc.rig_length > 0.0) || !std::isfinite(sc.rig_length)) return fail(ptr + "/rig_length", "must be > 0");
        for (size_t k = 0; k < r[i]["points"].size(); ++k) {
          auto pe = point(r[i]["points"][k], ptr + "/points/" + std::to_string(k));
          if (!pe) return pe.error();
          sc.points.push_back(*pe);
        }
        if (sc.points.size() < 2) return fail(ptr + "/points", "needs at least two points");
        map.scale_chains.push_back(std::move(sc));
      }
    }
    if (doc.contains("calibration_frame")) {
      const json& c = doc["calibration_frame"];
      if (!c.is_number_integer() || c.get<long long>() < 0 || c.get<long long>() > 2147483647LL)
        return fail("/calibration_frame", "expected a frame index (an integer >= 0)");
      map.calibration_frame = static_cast<int>(c.get<long long>());
    }
    if (doc.contains("points")) {
      if (!doc["points"].is_object()) return fail("/points", "expected an object of named points");
      for (const auto& [k, v] : doc["points"].items()) {
        auto p = point(v, "/points/" + k);
        if (!p) return p.error();
        map.named_points[k] = *p;
      }
    }
    if (doc.contains("unmatched") && doc["unmatched"].is_array())
      for (const auto& u : doc["unmatched"])
        if (u.is_string()) map.unmatched.push_back(u.get<std::string>());
    if (!doc.contains("joints") || !doc["joints"].is_array()) return fail("/joints", "expected an array \"joints\"");
    const json& joints = doc["joints"];
    for (size_t i = 0; i < joints.size(); ++i) {
      const std::string ptr = "/joints/" + std::to_string(i);
      const json& jj = joints[i];
      if (!jj.is_object() || !jj.contains("joint") || !jj["joint"].is_string())
        return fail(ptr, "expected an object with \"joint\": name");
      keypoints::JointMapping m;
      m.joint = jj["joint"].get<std::string>();
      if (jj.contains("point")) {
        auto p = point(jj["point"], ptr + "/point");
        if (!p) return p.error();
        m.point = *p;
      }
      if (jj.contains("weight")) {
        if (!jj["weight"].is_number() || !(jj["weight"].get<double>() >= 0.0) || !std::isfinite(jj["weight"].get<double>()))
          return fail(ptr + "/weight", "weight must be a finite number >= 0");
        m.weight = jj["weight"].get<double>();
      }
      if (jj.contains("refs")) {
        if (!jj["refs"].is_array()) return fail(ptr + "/refs", "expected an array of references");
        for (size_t r = 0; r < jj["refs"].size(); ++r) {
          auto rr = ref(jj["refs"][r], ptr + "/refs/" + std::to_string(r));
          if (!rr) return rr.error();
          m.refs.push_back(*rr);
        }
      }
      if (jj.contains("cluster")) {
        const json& c = jj["cluster"];
        if (!c.is_array() || c.size() < 3 || c.size() > kMaxClusterMarkers)
          return fail(ptr + "/cluster", "expected an array of 3 to " + std::to_string(kMaxClusterMarkers) +
                                            " marker names (points rigidly attached to the bone)");
        for (size_t k = 0; k < c.size(); ++k) {
          if (!c[k].is_string()) return fail(ptr + "/cluster/" + std::to_string(k), "expected a marker name (string)");
          const std::string mk = c[k].get<std::string>();
          if (std::find(m.cluster.begin(), m.cluster.end(), mk) != m.cluster.end())
            return fail(ptr + "/cluster/" + std::to_string(k), "marker '" + mk + "' appears twice in the cluster");
          m.cluster.push_back(mk);
        }
      }
      if (!m.point && m.refs.empty() && m.cluster.empty())
        return fail(ptr, "joint '" + m.joint + "' has neither a \"point\" nor \"refs\" nor a \"cluster\"");
      map.joints.push_back(std::move(m));
    }
    return map;
  }
};

json point_json(const keypoints::PointExpr& e) {
  if (e.mean_of.size() == 1) return e.mean_of[0];
  return e.mean_of;
}

const char* axis_name(BodyAxis a) {
  for (const auto& [x, n] : kAxes)
    if (x == a) return n;
  return "left";
}

}  // namespace

Result<keypoints::JointMap> read_joint_map_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                                       const Limits& limits) {
  if (bytes.size() > limits.max_file_bytes)
    return make_error(ErrorCode::Limit, "map file too large", name);
  int depth = 0, max_depth = 0;
  const json::parser_callback_t cb = [&](int d, json::parse_event_t ev, json&) {
    if (ev == json::parse_event_t::object_start || ev == json::parse_event_t::array_start) max_depth = std::max(max_depth, d + 1);
    depth = d;
    return max_depth <= limits.max_json_depth;
  };
  json doc;
  try {
    doc = json::parse(reinterpret_cast<const char*>(bytes.data()), reinterpret_cast<const char*>(bytes.data()) + bytes.size(), cb);
  } catch (const json::parse_error& e) {
    return make_error(ErrorCode::Parse, std::string("not valid JSON: ") + e.what(), name + ": byte " + std::to_string(e.byte));
  } catch (const std::exception& e) {
    return make_error(ErrorCode::Parse, std::string("not valid JSON: ") + e.what(), name);
  }
  (void)depth;
  if (max_depth > limits.max_json_depth)
    return make_error(ErrorCode::Limit, "JSON nesting deeper than " + std::to_string(limits.max_json_depth), name);
  try {
    return Reader{name}.read(doc);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::Format, std::string("unexpected value: ") + e.what(), name);
  }
}

Result<keypoints::JointMap> read_joint_map(const std::string& path, const Limits& limits) {
  auto bytes = read_file(path, limits.max_file_bytes);
  if (!bytes) return bytes.error();
  return read_joint_map_from_memory(*bytes, path, limits);
}

std::string joint_map_to_json(const keypoints::JointMap& map) {
  json doc;
  doc["format"] = "keyrig.map";
  doc["version"] = 1;
  if (!map.root.empty()) doc["root"] = map.root;
  if (!map.root_point_on_rig.empty()) doc["root_point_on_rig"] = map.root_point_on_rig;
  if (!map.scale_chains.empty()) {
    json chains = json::array();
    for (const auto& sc : map.scale_chains) {
      json pts = json::array();
      for (const auto& pe : sc.points) pts.push_back(point_json(pe));
      chains.push_back({{"rig_length", sc.rig_length}, {"points", pts}});
    }
    doc["scale_chains"] = chains;
  }
  if (map.calibration_frame != 0) doc["calibration_frame"] = map.calibration_frame;
  json points = json::object();
  for (const auto& [k, v] : map.named_points) points[k] = point_json(v);
  doc["points"] = points;
  json joints = json::array();
  for (const auto& m : map.joints) {
    json jj;
    jj["joint"] = m.joint;
    if (m.point) jj["point"] = point_json(*m.point);
    if (m.weight != 1.0) jj["weight"] = m.weight;
    json refs = json::array();
    for (const auto& r : m.refs) {
      json jr;
      switch (r.rig.kind) {
        case keypoints::RigVector::Kind::Joints:
          jr["rig"] = {r.rig.from + (r.rig.from_tail ? "@tail" : ""), r.rig.to + (r.rig.to_tail ? "@tail" : "")};
          break;
        case keypoints::RigVector::Kind::BodyAxis:
          jr["rig"] = {{"axis", axis_name(r.rig.axis)}};
          break;
        case keypoints::RigVector::Kind::Bend:
          jr["rig"] = {{"bend", {r.rig.from, r.rig.to}}, {"toward", axis_name(r.rig.axis)}};
          if (r.rig.free_twist_from_deg != 180.0) jr["rig"]["free_twist_from_deg"] = r.rig.free_twist_from_deg;
          break;
        case keypoints::RigVector::Kind::Direction:
          jr["rig"] = {{"direction", {r.rig.direction.x(), r.rig.direction.y(), r.rig.direction.z()}}};
          break;
      }
      if (r.points.kind == keypoints::PointVector::Kind::Points)
        jr["points"] = json::array({point_json(r.points.from), point_json(r.points.to)});
      else
        jr["points"] = {{"bend", json::array({point_json(r.points.a), point_json(r.points.b), point_json(r.points.c)})}};
      if (r.weight != 1.0) jr["weight"] = r.weight;
      refs.push_back(jr);
    }
    if (!refs.empty()) jj["refs"] = refs;
    if (!m.cluster.empty()) jj["cluster"] = m.cluster;
    joints.push_back(jj);
  }
  doc["joints"] = joints;
  if (!map.unmatched.empty()) doc["unmatched"] = map.unmatched;
  return doc.dump(2) + "\n";
}

}  // namespace keyrig::io
