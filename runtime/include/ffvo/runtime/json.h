// A small JSON value: parse and serialize objects, arrays, strings, numbers, bools and null.
// Used for the model config inside weight blobs, safetensors headers, run manifests and
// summaries. Objects keep insertion order (so files diff cleanly) and refuse duplicate keys.
//
//   Json cfg = Json::parse(text, "model.ffvo: config");
//   int depth = int(cfg.at("depth").as_int());
//   Json out = Json::object();
//   out["frames"] = 12;
//   std::string s = out.dump(2);
//
// Parse errors are ffvo::Error "<source>: line L, column C: <problem>"; type errors are
// ffvo::Error "expected number, got string" (prefixed with the key by at()).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ffvo {

class Json {
 public:
  enum class Type { Null, Bool, Number, String, Array, Object };
  using Members = std::vector<std::pair<std::string, Json>>;

  Json() = default;                 // null
  Json(std::nullptr_t) {}           // NOLINT: implicit by design, like the literals below
  Json(bool b) : type_(Type::Bool), bool_(b) {}
  Json(int v) : Json((long long)v) {}
  Json(unsigned v) : Json((long long)v) {}
  Json(long v) : Json((long long)v) {}
  Json(long long v) : type_(Type::Number), is_int_(true), int_(v), num_(double(v)) {}
  Json(unsigned long v);            // throws if above INT64_MAX
  Json(unsigned long long v);
  Json(double v);                   // stored as given; dump() throws on NaN / infinity
  Json(float v) : Json(double(v)) {}
  Json(const char* s) : type_(Type::String), str_(s) {}
  Json(std::string s) : type_(Type::String), str_(std::move(s)) {}

  static Json array();
  static Json object();
  static Json parse(const std::string& text, const std::string& source = "JSON");
  static Json parse(const char* data, size_t n, const std::string& source = "JSON");

  Type type() const { return type_; }
  const char* type_name() const;
  bool is_null() const { return type_ == Type::Null; }
  bool is_bool() const { return type_ == Type::Bool; }
  bool is_number() const { return type_ == Type::Number; }
  bool is_integer() const { return type_ == Type::Number && is_int_; }  // written without . or e
  bool is_string() const { return type_ == Type::String; }
  bool is_array() const { return type_ == Type::Array; }
  bool is_object() const { return type_ == Type::Object; }

  // Typed access; each throws ffvo::Error on the wrong type.
  bool as_bool() const;
  double as_number() const;
  int64_t as_int() const;  // integers, or numbers with an exact integer value in int64 range
  const std::string& as_string() const;
  const std::vector<Json>& as_array() const;
  std::vector<Json>& as_array();
  const Members& as_object() const;
  Members& as_object();

  size_t size() const;  // elements of an array / members of an object, else 0

  // Objects.
  const Json* find(const std::string& key) const;  // nullptr when absent (or not an object)
  bool contains(const std::string& key) const { return find(key) != nullptr; }
  const Json& at(const std::string& key) const;    // throws "missing key 'k'"
  Json& operator[](const std::string& key);        // inserts null when absent; null -> object
  // Typed member access with the key in the error: "key 'depth': expected number, got string".
  int64_t get_int(const std::string& key) const;
  double get_number(const std::string& key) const;
  const std::string& get_string(const std::string& key) const;
  bool get_bool(const std::string& key) const;

  // Arrays.
  const Json& operator[](size_t i) const;          // throws when out of range
  Json& push_back(Json v);                         // null -> array

  // indent < 0: compact one line; indent >= 0: pretty, that many spaces per level.
  std::string dump(int indent = -1) const;

  bool operator==(const Json& o) const;
  bool operator!=(const Json& o) const { return !(*this == o); }

 private:
  Type type_ = Type::Null;
  bool bool_ = false;
  bool is_int_ = false;
  int64_t int_ = 0;
  double num_ = 0.0;
  std::string str_;
  std::vector<Json> arr_;
  Members obj_;
  friend class JsonParser;
};

// Quotes and escapes a string as a JSON string literal.
std::string json_quote(const std::string& s);

}  // namespace ffvo
