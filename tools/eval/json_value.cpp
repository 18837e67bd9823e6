#include "tools/eval/json_value.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace balins::eval {

class JsonParser {
 public:
  JsonParser(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  JsonValue document() {
    JsonValue v = value(0);
    skipSpace();
    if (pos_ != text_.size()) fail("unexpected text after the JSON value");
    return v;
  }

 private:
  static constexpr int kMaxDepth = 64;  // bounds the recursion on hostile input

  [[noreturn]] void fail(const std::string& what) const {
    int line = 1, column = 1;
    for (std::size_t i = 0; i < pos_ && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    throw std::runtime_error(source_ + ":" + std::to_string(line) + ":" + std::to_string(column) +
                             ": " + what);
  }

  void skipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r')) ++pos_;
  }

  bool consume(const char* word) {
    const std::size_t n = std::char_traits<char>::length(word);
    if (text_.compare(pos_, n, word) == 0) {
      pos_ += n;
      return true;
    }
    return false;
  }

  JsonValue value(int depth) {
    if (depth > kMaxDepth) fail("nesting deeper than 64");
    skipSpace();
    if (pos_ >= text_.size()) fail("unexpected end of input");
    JsonValue v;
    const char c = text_[pos_];
    if (c == '{') {
      v.type_ = JsonValue::Type::kObject;
      ++pos_;
      skipSpace();
      if (consume("}")) return v;
      while (true) {
        skipSpace();
        if (pos_ >= text_.size() || text_[pos_] != '"') fail("expected a string key");
        const std::string key = string();
        skipSpace();
        if (!consume(":")) fail("expected ':' after key \"" + key + "\"");
        if (v.object_.count(key)) fail("duplicate key \"" + key + "\"");
        v.object_.emplace(key, value(depth + 1));
        skipSpace();
        if (consume("}")) return v;
        if (!consume(",")) fail("expected ',' or '}'");
      }
    }
    if (c == '[') {
      v.type_ = JsonValue::Type::kArray;
      ++pos_;
      skipSpace();
      if (consume("]")) return v;
      while (true) {
        v.array_.push_back(value(depth + 1));
        skipSpace();
        if (consume("]")) return v;
        if (!consume(",")) fail("expected ',' or ']'");
      }
    }
    if (c == '"') {
      v.type_ = JsonValue::Type::kString;
      v.string_ = string();
      return v;
    }
    if (consume("true")) {
      v.type_ = JsonValue::Type::kBool;
      v.bool_ = true;
      return v;
    }
    if (consume("false")) {
      v.type_ = JsonValue::Type::kBool;
      return v;
    }
    if (consume("null")) return v;
    v.type_ = JsonValue::Type::kNumber;
    v.number_ = number();
    return v;
  }

  double number() {
    // JSON grammar: -? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?
    const std::size_t start = pos_;
    auto digits = [&]() {
      const std::size_t s = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ > s;
    };
    if (pos_ < text_.size() && text_[pos_] == '-') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '0') {
      ++pos_;  // a leading 0 stands alone ("01" is not JSON)
    } else if (!digits()) {
      fail("expected a value");
    }
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      if (!digits()) fail("expected digits after '.'");
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      if (!digits()) fail("expected digits in the exponent");
    }
    double value = 0.0;
    const auto r = std::from_chars(text_.data() + start, text_.data() + pos_, value);
    if (r.ec != std::errc() || !std::isfinite(value)) fail("number out of range");
    return value;
  }

  std::string string() {
    ++pos_;  // opening quote
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail("unterminated string");
      const char c = text_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= text_.size()) fail("unterminated escape");
      const char e = text_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (pos_ + 4 > text_.size()) fail("short \\u escape");
          unsigned code = 0;
          const auto r = std::from_chars(text_.data() + pos_, text_.data() + pos_ + 4, code, 16);
          if (r.ec != std::errc() || r.ptr != text_.data() + pos_ + 4) fail("bad \\u escape");
          pos_ += 4;
          // UTF-8 encoding of a BMP code point.
          if (code < 0x80) {
            out += char(code);
          } else if (code < 0x800) {
            out += char(0xC0 | (code >> 6));
            out += char(0x80 | (code & 0x3F));
          } else {
            out += char(0xE0 | (code >> 12));
            out += char(0x80 | ((code >> 6) & 0x3F));
            out += char(0x80 | (code & 0x3F));
          }
          break;
        }
        default: fail(std::string("bad escape \\") + e);
      }
    }
  }

  const std::string& text_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

namespace {
[[noreturn]] void typeError(const std::string& what, const char* expected) {
  throw std::runtime_error(what + ": expected " + expected);
}
}  // namespace

bool JsonValue::asBool(const std::string& what) const {
  if (type_ != Type::kBool) typeError(what, "true or false");
  return bool_;
}
double JsonValue::asNumber(const std::string& what) const {
  if (type_ != Type::kNumber) typeError(what, "a number");
  return number_;
}
const std::string& JsonValue::asString(const std::string& what) const {
  if (type_ != Type::kString) typeError(what, "a string");
  return string_;
}
const std::vector<JsonValue>& JsonValue::asArray(const std::string& what) const {
  if (type_ != Type::kArray) typeError(what, "an array");
  return array_;
}
const JsonValue& JsonValue::at(const std::string& key, const std::string& what) const {
  if (type_ != Type::kObject) typeError(what, "an object");
  const auto it = object_.find(key);
  if (it == object_.end()) throw std::runtime_error(what + ": missing key \"" + key + "\"");
  return it->second;
}
bool JsonValue::has(const std::string& key) const {
  return type_ == Type::kObject && object_.count(key) > 0;
}

std::vector<std::string> JsonValue::keys() const {
  std::vector<std::string> names;
  for (const auto& member : object_) names.push_back(member.first);
  return names;
}

JsonValue JsonValue::parse(const std::string& text, const std::string& source_name) {
  return JsonParser(text, source_name).document();
}

JsonValue JsonValue::parseFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path);
}

}  // namespace balins::eval
