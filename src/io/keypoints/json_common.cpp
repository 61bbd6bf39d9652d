// JSON parsing shared by the keypoint readers. We drive nlohmann's SAX parser ourselves so that
// (1) nesting depth is limited before any value is built, (2) errors are reported without
// exceptions, and (3) a number overflowing to infinity (1e999) is located by its JSON pointer.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <new>
#include <vector>

#include "keypoints_detail.hpp"

namespace keyrig::io::keypoints_detail {

namespace {

// Forwards to nlohmann's DOM builder while keeping the JSON pointer of the current value.
class TrackingSax {
 public:
  TrackingSax(Json& root, int max_depth) : dom_(root, /*allow_exceptions=*/false), max_depth_(max_depth) {}

  bool null() { on_value(); return dom_.null(); }
  bool boolean(bool v) { on_value(); return dom_.boolean(v); }
  bool number_integer(Json::number_integer_t v) { on_value(); return dom_.number_integer(v); }
  bool number_unsigned(Json::number_unsigned_t v) { on_value(); return dom_.number_unsigned(v); }
  bool number_float(Json::number_float_t v, const Json::string_t& s) {
    on_value();
    return dom_.number_float(v, s);
  }
  bool string(Json::string_t& v) { on_value(); return dom_.string(v); }
  bool binary(Json::binary_t& v) { on_value(); return dom_.binary(v); }
  bool start_object(std::size_t n) {
    on_value();
    if (!push(false)) return false;
    return dom_.start_object(n);
  }
  bool key(Json::string_t& k) {
    stack_.back().key = k;
    return dom_.key(k);
  }
  bool end_object() {
    stack_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    on_value();
    if (!push(true)) return false;
    return dom_.start_array(n);
  }
  bool end_array() {
    stack_.pop_back();
    return dom_.end_array();
  }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& /*token*/, const Exception& ex) {
    failed_ = true;
    byte_ = position;
    what_ = ex.what();
    overflow_ = ex.id == 406;  // out_of_range.406: number overflow
    pointer_ = pending_pointer(/*innermost_pending=*/true);
    return false;
  }

  bool failed() const { return failed_; }
  bool depth_exceeded() const { return depth_exceeded_; }
  std::size_t byte() const { return byte_; }
  const std::string& what() const { return what_; }
  bool overflow() const { return overflow_; }
  const std::string& pointer() const { return pointer_; }

 private:
  struct Level {
    bool array = false;
    std::size_t next = 0;  // arrays: index of the next element
    std::string key;       // objects: last key
  };

  void on_value() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().next;
  }
  bool push(bool array) {
    if (static_cast<std::int64_t>(stack_.size()) + 1 > max_depth_) {
      depth_exceeded_ = true;
      pointer_ = pending_pointer(/*innermost_pending=*/false);
      return false;
    }
    stack_.push_back(Level{array, 0, {}});
    return true;
  }
  // Pointer of the value being parsed: enclosing levels name their current element; with
  // `innermost_pending` the innermost level names the element that comes next (a value whose
  // SAX event has not been sent yet).
  std::string pending_pointer(bool innermost_pending) const {
    std::string p;
    for (std::size_t i = 0; i < stack_.size(); ++i) {
      const Level& l = stack_[i];
      const bool innermost = innermost_pending && i + 1 == stack_.size();
      if (l.array) {
        const std::size_t idx = innermost ? l.next : (l.next == 0 ? 0 : l.next - 1);
        p = pointer_join(p, idx);
      } else {
        p = pointer_join(p, l.key);
      }
    }
    return p;
  }

  nlohmann::detail::json_sax_dom_parser<Json> dom_;
  std::int64_t max_depth_;
  std::vector<Level> stack_;
  bool failed_ = false;
  bool depth_exceeded_ = false;
  bool overflow_ = false;
  std::size_t byte_ = 0;
  std::string what_;
  std::string pointer_;
};

// "name:line:column" of byte offset `byte` (0-based; nlohmann reports the count of characters
// read, i.e. one past the offending one).
std::string text_where(std::string_view text, std::size_t byte, const std::string& name,
                       int first_line) {
  const std::size_t end = std::min(byte, text.size());
  std::int64_t line = first_line;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n' && i + 1 < end) {
      ++line;
      line_start = i + 1;
    }
  }
  const std::size_t column = end > line_start ? end - line_start : 1;
  return name + ":" + std::to_string(line) + ":" + std::to_string(column);
}

// nlohmann's message without its "[json.exception...] parse error at line L, column C: " prefix
// (its line numbers are relative to the parsed text, which for JSON Lines is one line).
std::string short_message(const std::string& what) {
  const std::size_t colon = what.find(": ");
  if (what.find("parse error") != std::string::npos && colon != std::string::npos)
    return what.substr(colon + 2);
  const std::size_t bracket = what.find("] ");
  return bracket == std::string::npos ? what : what.substr(bracket + 2);
}

}  // namespace

Result<Json> parse_json(std::string_view text, const std::string& name, int max_depth,
                        int first_line) {
  try {
    Json root;
    TrackingSax sax(root, max_depth);
    const bool ok = Json::sax_parse(text.begin(), text.end(), &sax,
                                    Json::input_format_t::json, /*strict=*/true);
    if (ok && !sax.failed() && !sax.depth_exceeded()) return root;
    if (sax.depth_exceeded())
      return make_error(ErrorCode::Limit,
                        "JSON nesting deeper than the limit of " + std::to_string(max_depth),
                        json_where(name, sax.pointer()));
    if (sax.overflow())
      return make_error(ErrorCode::Format,
                        "expected a finite number, found one that overflows to infinity (" +
                            short_message(sax.what()) + ")",
                        json_where(name, sax.pointer()));
    return make_error(ErrorCode::Parse,
                      "malformed JSON at byte " + std::to_string(sax.byte()) + ": " +
                          short_message(sax.what()),
                      text_where(text, sax.byte(), name, first_line));
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::Limit, "out of memory while parsing JSON", name);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::Parse, std::string("malformed JSON: ") + e.what(), name);
  }
}

std::string json_where(const std::string& name, const std::string& pointer) {
  return name + ": " + (pointer.empty() ? std::string("/") : pointer);
}

std::string pointer_join(const std::string& pointer, std::string_view token) {
  std::string p = pointer;
  p += '/';
  for (char c : token) {
    if (c == '~') p += "~0";
    else if (c == '/') p += "~1";
    else p += c;
  }
  return p;
}

std::string pointer_join(const std::string& pointer, std::size_t index) {
  return pointer + "/" + std::to_string(index);
}

std::string describe(const Json& v) {
  switch (v.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return v.get<bool>() ? "boolean true" : "boolean false";
    case Json::value_t::string: {
      std::string s = v.get_ref<const std::string&>();
      if (s.size() > 40) s = s.substr(0, 40) + "...";
      return "string \"" + s + "\"";
    }
    case Json::value_t::array: return "array of " + std::to_string(v.size());
    case Json::value_t::object: return "object";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "number " + v.dump();
    default: return v.type_name();
  }
}

std::string_view strip_bom(std::string_view text) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
    return text.substr(3);
  return text;
}

}  // namespace keyrig::io::keypoints_detail
