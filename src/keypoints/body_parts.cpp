#include "keyrig/keypoints/body_parts.hpp"

#include <cctype>
#include <optional>

namespace keyrig::keypoints {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool contains(const std::string& s, std::string_view word) { return s.find(word) != std::string::npos; }

// The name with its side marker replaced by a placeholder, and the side (+1 left, −1 right), or
// nullopt when the name carries no side marker. Tried in order: the words left/right anywhere
// (any case), a leading L/R before an upper-case letter (CMU: LHipJoint), a trailing _L/_R, .L/.R
// or _l/_r (Bandai, Blender).
std::optional<std::pair<std::string, int>> side_of(const std::string& name) {
  const std::string low = lower(name);
  for (const auto& [word, side] : {std::pair<std::string_view, int>{"left", 1}, {"right", -1}}) {
    const size_t at = low.find(word);
    if (at != std::string::npos) {
      std::string key = low;
      key.replace(at, word.size(), "#");
      return std::pair{key, side};
    }
  }
  if (name.size() >= 2 && (name[0] == 'L' || name[0] == 'R') &&
      std::isupper(static_cast<unsigned char>(name[1])))
    return std::pair{"#" + low.substr(1), name[0] == 'L' ? 1 : -1};
  if (name.size() >= 3) {
    const char sep = name[name.size() - 2];
    const char s = static_cast<char>(std::tolower(static_cast<unsigned char>(name.back())));
    if ((sep == '_' || sep == '.') && (s == 'l' || s == 'r'))
      return std::pair{low.substr(0, low.size() - 1) + "#", s == 'l' ? 1 : -1};
  }
  return std::nullopt;
}

}  // namespace

std::vector<std::pair<int, int>> mirror_pairs(const std::vector<std::string>& names) {
  std::vector<std::optional<std::pair<std::string, int>>> sides;
  sides.reserve(names.size());
  for (const std::string& n : names) sides.push_back(side_of(n));
  std::vector<std::pair<int, int>> pairs;
  std::vector<bool> used(names.size(), false);
  for (size_t l = 0; l < names.size(); ++l) {
    if (!sides[l] || sides[l]->second != 1 || used[l]) continue;
    for (size_t r = 0; r < names.size(); ++r) {
      if (used[r] || !sides[r] || sides[r]->second != -1 || sides[r]->first != sides[l]->first) continue;
      pairs.emplace_back(static_cast<int>(l), static_cast<int>(r));
      used[l] = used[r] = true;
      break;
    }
  }
  return pairs;
}

std::string_view body_part_id(BodyPart part) {
  switch (part) {
    case BodyPart::Torso: return "torso";
    case BodyPart::Head: return "head";
    case BodyPart::Arm: return "arm";
    case BodyPart::Hand: return "hand";
    case BodyPart::Leg: return "leg";
    case BodyPart::Foot: return "foot";
  }
  return "torso";
}

BodyPart body_part_of(std::string_view name) {
  const std::string n = lower(name);
  for (std::string_view w : {"foot", "ankle", "toe", "heel"})
    if (contains(n, w)) return BodyPart::Foot;
  for (std::string_view w : {"hand", "wrist", "finger", "thumb", "index", "pinky"})
    if (contains(n, w)) return BodyPart::Hand;
  for (std::string_view w : {"shoulder", "clavicle", "collar", "elbow", "arm"})
    if (contains(n, w)) return BodyPart::Arm;
  if (n != "hips" && n != "hip_center")
    for (std::string_view w : {"hip", "thigh", "knee", "leg"})
      if (contains(n, w)) return BodyPart::Leg;
  for (std::string_view w : {"head", "neck", "nose", "eye", "ear", "mouth"})
    if (contains(n, w)) return BodyPart::Head;
  return BodyPart::Torso;
}

}  // namespace keyrig::keypoints
