// A small strict JSON reader (RFC 8259 subset: no \u surrogate pairs beyond
// the BMP), for reading back the metrics files balins writes. Errors name the
// source, line and column.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace balins::eval {

class JsonValue {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };

  Type type() const { return type_; }
  bool isNull() const { return type_ == Type::kNull; }
  // Typed access; throws std::runtime_error "<what>: expected a number" etc.
  bool asBool(const std::string& what) const;
  double asNumber(const std::string& what) const;
  const std::string& asString(const std::string& what) const;
  const std::vector<JsonValue>& asArray(const std::string& what) const;
  // Object member; throws when this is not an object or the key is missing.
  const JsonValue& at(const std::string& key, const std::string& what) const;
  bool has(const std::string& key) const;
  // An object's member names, sorted; empty for any other type.
  std::vector<std::string> keys() const;

  static JsonValue parse(const std::string& text, const std::string& source_name);
  static JsonValue parseFile(const std::string& path);

 private:
  friend class JsonParser;
  Type type_ = Type::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<JsonValue> array_;
  std::map<std::string, JsonValue> object_;
};

}  // namespace balins::eval
