// JSON values, a recursive-descent parser (depth-limited, so hostile input cannot overflow the
// stack) and a serializer that writes numbers in their shortest round-trip form.
#include "ffvo/runtime/json.h"

#include <charconv>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_set>

#include "ffvo/runtime/error.h"

namespace ffvo {

namespace {
constexpr int kMaxDepth = 200;

Error type_error(const char* want, const Json& got) {
  return Error(std::string("expected ") + want + ", got " + got.type_name());
}
}  // namespace

Json::Json(unsigned long v) : type_(Type::Number), is_int_(true) {
  if (v > uint64_t(std::numeric_limits<int64_t>::max()))
    throw Error("JSON: integer " + std::to_string(v) + " does not fit in int64");
  int_ = int64_t(v);
  num_ = double(v);
}
Json::Json(unsigned long long v) : Json((unsigned long)v) {}

Json::Json(double v) : type_(Type::Number), num_(v) {}

Json Json::array() {
  Json j;
  j.type_ = Type::Array;
  return j;
}

Json Json::object() {
  Json j;
  j.type_ = Type::Object;
  return j;
}

const char* Json::type_name() const {
  switch (type_) {
    case Type::Null: return "null";
    case Type::Bool: return "bool";
    case Type::Number: return "number";
    case Type::String: return "string";
    case Type::Array: return "array";
    case Type::Object: return "object";
  }
  return "?";
}

bool Json::as_bool() const {
  if (type_ != Type::Bool) throw type_error("bool", *this);
  return bool_;
}

double Json::as_number() const {
  if (type_ != Type::Number) throw type_error("number", *this);
  return num_;
}

int64_t Json::as_int() const {
  if (type_ != Type::Number) throw type_error("integer", *this);
  if (is_int_) return int_;
  // 2^63 is exactly representable; anything >= it does not fit.
  if (!(num_ >= -9223372036854775808.0 && num_ < 9223372036854775808.0) ||
      std::floor(num_) != num_)
    throw Error("expected integer, got " + dump());
  return int64_t(num_);
}

const std::string& Json::as_string() const {
  if (type_ != Type::String) throw type_error("string", *this);
  return str_;
}

const std::vector<Json>& Json::as_array() const {
  if (type_ != Type::Array) throw type_error("array", *this);
  return arr_;
}
std::vector<Json>& Json::as_array() {
  if (type_ != Type::Array) throw type_error("array", *this);
  return arr_;
}

const Json::Members& Json::as_object() const {
  if (type_ != Type::Object) throw type_error("object", *this);
  return obj_;
}
Json::Members& Json::as_object() {
  if (type_ != Type::Object) throw type_error("object", *this);
  return obj_;
}

size_t Json::size() const {
  if (type_ == Type::Array) return arr_.size();
  if (type_ == Type::Object) return obj_.size();
  return 0;
}

const Json* Json::find(const std::string& key) const {
  if (type_ != Type::Object) return nullptr;
  for (const auto& m : obj_)
    if (m.first == key) return &m.second;
  return nullptr;
}

const Json& Json::at(const std::string& key) const {
  if (type_ != Type::Object) throw Error("key '" + key + "': " + type_error("object", *this).what());
  const Json* j = find(key);
  if (!j) throw Error("missing key '" + key + "'");
  return *j;
}

Json& Json::operator[](const std::string& key) {
  if (type_ == Type::Null) type_ = Type::Object;
  if (type_ != Type::Object) throw Error("key '" + key + "': " + type_error("object", *this).what());
  for (auto& m : obj_)
    if (m.first == key) return m.second;
  obj_.emplace_back(key, Json());
  return obj_.back().second;
}

namespace {
template <class F>
auto with_key(const std::string& key, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    throw Error("key '" + key + "': " + e.what());
  }
}
}  // namespace

int64_t Json::get_int(const std::string& key) const {
  const Json& j = at(key);
  return with_key(key, [&] { return j.as_int(); });
}
double Json::get_number(const std::string& key) const {
  const Json& j = at(key);
  return with_key(key, [&] { return j.as_number(); });
}
const std::string& Json::get_string(const std::string& key) const {
  const Json& j = at(key);
  return with_key(key, [&]() -> const std::string& { return j.as_string(); });
}
bool Json::get_bool(const std::string& key) const {
  const Json& j = at(key);
  return with_key(key, [&] { return j.as_bool(); });
}

const Json& Json::operator[](size_t i) const {
  const auto& a = as_array();
  if (i >= a.size())
    throw Error("index " + std::to_string(i) + " out of range (array of " +
                std::to_string(a.size()) + ")");
  return a[i];
}

Json& Json::push_back(Json v) {
  if (type_ == Type::Null) type_ = Type::Array;
  auto& a = as_array();
  a.push_back(std::move(v));
  return a.back();
}

bool Json::operator==(const Json& o) const {
  if (type_ != o.type_) return false;
  switch (type_) {
    case Type::Null: return true;
    case Type::Bool: return bool_ == o.bool_;
    case Type::Number:
      if (is_int_ && o.is_int_) return int_ == o.int_;
      return num_ == o.num_;
    case Type::String: return str_ == o.str_;
    case Type::Array: return arr_ == o.arr_;
    case Type::Object: return obj_ == o.obj_;
  }
  return false;
}

// ---------------------------------------------------------------- serializer

std::string json_quote(const std::string& s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += char(c);
        }
    }
  }
  out += '"';
  return out;
}

namespace {

void dump_number(std::string& out, int64_t i, double d, bool is_int) {
  char buf[64];
  if (is_int) {
    auto r = std::to_chars(buf, buf + sizeof buf, i);
    out.append(buf, r.ptr);
    return;
  }
  if (!std::isfinite(d))
    throw Error("JSON: cannot write " + std::string(std::isnan(d) ? "NaN" : "infinity") +
                " (JSON has no such number)");
  auto r = std::to_chars(buf, buf + sizeof buf, d);  // shortest form that reads back exactly
  std::string s(buf, r.ptr);
  // Keep it a JSON "real" so that it reads back as a non-integer number.
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  out += s;
}

void newline(std::string& out, int indent, int level) {
  if (indent < 0) return;
  out += '\n';
  out.append(size_t(indent) * size_t(level), ' ');
}

void dump_value(const Json& j, std::string& out, int indent, int level) {
  switch (j.type()) {
    case Json::Type::Null: out += "null"; break;
    case Json::Type::Bool: out += j.as_bool() ? "true" : "false"; break;
    case Json::Type::Number:
      dump_number(out, j.is_integer() ? j.as_int() : 0, j.as_number(), j.is_integer());
      break;
    case Json::Type::String: out += json_quote(j.as_string()); break;
    case Json::Type::Array: {
      const auto& a = j.as_array();
      if (indent >= 0 && !a.empty() && a.size() <= 16) {
        // Short arrays of scalars (shapes, offsets) stay on one line: "[3072, 1024]".
        bool scalars = true;
        for (const Json& e : a) scalars = scalars && !e.is_array() && !e.is_object();
        if (scalars) {
          out += '[';
          for (size_t i = 0; i < a.size(); ++i) {
            if (i) out += ", ";
            dump_value(a[i], out, -1, 0);
          }
          out += ']';
          break;
        }
      }
      out += '[';
      for (size_t i = 0; i < a.size(); ++i) {
        if (i) out += ',';
        newline(out, indent, level + 1);
        dump_value(a[i], out, indent, level + 1);
      }
      if (!a.empty()) newline(out, indent, level);
      out += ']';
      break;
    }
    case Json::Type::Object: {
      const auto& o = j.as_object();
      out += '{';
      for (size_t i = 0; i < o.size(); ++i) {
        if (i) out += ',';
        newline(out, indent, level + 1);
        out += json_quote(o[i].first);
        out += indent < 0 ? ":" : ": ";
        dump_value(o[i].second, out, indent, level + 1);
      }
      if (!o.empty()) newline(out, indent, level);
      out += '}';
      break;
    }
  }
}
}  // namespace

std::string Json::dump(int indent) const {
  std::string out;
  dump_value(*this, out, indent, 0);
  return out;
}

// ---------------------------------------------------------------- parser

class JsonParser {
 public:
  JsonParser(const char* p, size_t n, const std::string& source)
      : begin_(p), p_(p), end_(p + n), source_(source) {}

  Json parse_document() {
    skip_ws();
    Json v = parse_value(0);
    skip_ws();
    if (p_ != end_) fail("unexpected '" + printable(*p_) + "' after the end of the JSON value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { fail_at(p_, what); }

  [[noreturn]] void fail_at(const char* at, const std::string& what) const {
    int line = 1, col = 1;
    for (const char* q = begin_; q < at; ++q) {
      if (*q == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    throw Error(source_ + ": line " + std::to_string(line) + ", column " + std::to_string(col) +
                ": " + what);
  }

  static std::string printable(char c) {
    unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) return std::string(1, c);
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", u);
    return buf;
  }

  void skip_ws() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
  }

  Json parse_value(int depth) {
    if (depth > kMaxDepth) fail("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    if (p_ == end_) fail("unexpected end of input, expected a value");
    switch (*p_) {
      case '{': return parse_object(depth);
      case '[': return parse_array(depth);
      case '"': return Json(parse_string());
      case 't': expect_word("true"); return Json(true);
      case 'f': expect_word("false"); return Json(false);
      case 'n': expect_word("null"); return Json();
      default:
        if (*p_ == '-' || (*p_ >= '0' && *p_ <= '9')) return parse_number();
        fail("unexpected '" + printable(*p_) + "', expected a value");
    }
  }

  void expect_word(const char* w) {
    size_t n = std::strlen(w);
    if (size_t(end_ - p_) < n || std::memcmp(p_, w, n) != 0)
      fail(std::string("invalid literal, expected '") + w + "'");
    p_ += n;
  }

  Json parse_object(int depth) {
    ++p_;  // '{'
    Json obj = Json::object();
    skip_ws();
    if (p_ < end_ && *p_ == '}') {
      ++p_;
      return obj;
    }
    std::unordered_set<std::string> seen;  // linear search would be quadratic on hostile input
    for (;;) {
      skip_ws();
      if (p_ == end_) fail("unexpected end of input inside an object");
      if (*p_ != '"') fail("expected a string key, got '" + printable(*p_) + "'");
      const char* key_at = p_;
      std::string key = parse_string();
      if (!seen.insert(key).second) fail_at(key_at, "duplicate key '" + key + "'");
      skip_ws();
      if (p_ == end_ || *p_ != ':') fail("expected ':' after key '" + key + "'");
      ++p_;
      skip_ws();
      obj.obj_.emplace_back(std::move(key), parse_value(depth + 1));
      skip_ws();
      if (p_ == end_) fail("unexpected end of input inside an object");
      if (*p_ == ',') {
        ++p_;
        continue;
      }
      if (*p_ == '}') {
        ++p_;
        return obj;
      }
      fail("expected ',' or '}' in an object, got '" + printable(*p_) + "'");
    }
  }

  Json parse_array(int depth) {
    ++p_;  // '['
    Json arr = Json::array();
    skip_ws();
    if (p_ < end_ && *p_ == ']') {
      ++p_;
      return arr;
    }
    for (;;) {
      skip_ws();
      arr.arr_.push_back(parse_value(depth + 1));
      skip_ws();
      if (p_ == end_) fail("unexpected end of input inside an array");
      if (*p_ == ',') {
        ++p_;
        continue;
      }
      if (*p_ == ']') {
        ++p_;
        return arr;
      }
      fail("expected ',' or ']' in an array, got '" + printable(*p_) + "'");
    }
  }

  unsigned hex4() {
    if (end_ - p_ < 4) fail("truncated \\u escape");
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      char c = *p_++;
      v <<= 4;
      if (c >= '0' && c <= '9') v |= unsigned(c - '0');
      else if (c >= 'a' && c <= 'f') v |= unsigned(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') v |= unsigned(c - 'A' + 10);
      else { --p_; fail("invalid hex digit in \\u escape"); }
    }
    return v;
  }

  static void append_utf8(std::string& s, unsigned cp) {
    if (cp < 0x80) {
      s += char(cp);
    } else if (cp < 0x800) {
      s += char(0xc0 | (cp >> 6));
      s += char(0x80 | (cp & 0x3f));
    } else if (cp < 0x10000) {
      s += char(0xe0 | (cp >> 12));
      s += char(0x80 | ((cp >> 6) & 0x3f));
      s += char(0x80 | (cp & 0x3f));
    } else {
      s += char(0xf0 | (cp >> 18));
      s += char(0x80 | ((cp >> 12) & 0x3f));
      s += char(0x80 | ((cp >> 6) & 0x3f));
      s += char(0x80 | (cp & 0x3f));
    }
  }

  std::string parse_string() {
    const char* start = p_;
    ++p_;  // '"'
    std::string s;
    for (;;) {
      if (p_ == end_) fail_at(start, "unterminated string");
      char c = *p_;
      if (c == '"') {
        ++p_;
        return s;
      }
      if (static_cast<unsigned char>(c) < 0x20)
        fail("control character " + printable(c) + " inside a string (must be escaped)");
      if (c != '\\') {
        s += c;
        ++p_;
        continue;
      }
      ++p_;
      if (p_ == end_) fail_at(start, "unterminated string");
      char e = *p_++;
      switch (e) {
        case '"': s += '"'; break;
        case '\\': s += '\\'; break;
        case '/': s += '/'; break;
        case 'b': s += '\b'; break;
        case 'f': s += '\f'; break;
        case 'n': s += '\n'; break;
        case 'r': s += '\r'; break;
        case 't': s += '\t'; break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xd800 && cp < 0xdc00) {  // high surrogate: a low one must follow
            if (end_ - p_ < 6 || p_[0] != '\\' || p_[1] != 'u')
              fail("unpaired surrogate in \\u escape");
            p_ += 2;
            unsigned lo = hex4();
            if (lo < 0xdc00 || lo >= 0xe000) fail("unpaired surrogate in \\u escape");
            cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
          } else if (cp >= 0xdc00 && cp < 0xe000) {
            fail("unpaired surrogate in \\u escape");
          }
          append_utf8(s, cp);
          break;
        }
        default:
          --p_;
          fail("invalid escape '\\" + printable(e) + "'");
      }
    }
  }

  Json parse_number() {
    const char* start = p_;
    bool is_int = true;
    if (*p_ == '-') ++p_;
    if (p_ == end_ || !(*p_ >= '0' && *p_ <= '9')) fail("invalid number: expected a digit");
    if (*p_ == '0') {
      ++p_;
      if (p_ < end_ && *p_ >= '0' && *p_ <= '9') fail("invalid number: leading zero");
    } else {
      while (p_ < end_ && *p_ >= '0' && *p_ <= '9') ++p_;
    }
    if (p_ < end_ && *p_ == '.') {
      is_int = false;
      ++p_;
      if (p_ == end_ || !(*p_ >= '0' && *p_ <= '9'))
        fail("invalid number: expected a digit after '.'");
      while (p_ < end_ && *p_ >= '0' && *p_ <= '9') ++p_;
    }
    if (p_ < end_ && (*p_ == 'e' || *p_ == 'E')) {
      is_int = false;
      ++p_;
      if (p_ < end_ && (*p_ == '+' || *p_ == '-')) ++p_;
      if (p_ == end_ || !(*p_ >= '0' && *p_ <= '9'))
        fail("invalid number: expected a digit in the exponent");
      while (p_ < end_ && *p_ >= '0' && *p_ <= '9') ++p_;
    }
    if (is_int) {
      int64_t v = 0;
      auto r = std::from_chars(start, p_, v);
      if (r.ec == std::errc() && r.ptr == p_) return Json((long long)v);
      // Too large for int64: keep it as a double (JSON numbers have no range limit).
    }
    double d = 0;
    auto r = std::from_chars(start, p_, d);
    if (r.ec == std::errc::result_out_of_range) fail_at(start, "number out of range");
    if (r.ec != std::errc() || r.ptr != p_) fail_at(start, "invalid number");
    return Json(d);
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  const std::string& source_;
};

Json Json::parse(const char* data, size_t n, const std::string& source) {
  JsonParser parser(data, n, source);
  return parser.parse_document();
}

Json Json::parse(const std::string& text, const std::string& source) {
  return parse(text.data(), text.size(), source);
}

}  // namespace ffvo
