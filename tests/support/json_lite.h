// A small JSON reader for test data files (RFC 8259 values; strings with the common
// escapes, \uXXXX kept to the Basic Multilingual Plane). Header-only, test use only: the
// library itself has no JSON dependency.
//
// Parse() throws std::runtime_error naming the byte offset of the first error.
#ifndef UAVCR_TESTS_SUPPORT_JSON_LITE_H_
#define UAVCR_TESTS_SUPPORT_JSON_LITE_H_

#include <cctype>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace uavcr::test_support {

class Json {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::kNull; }
  bool Has(const std::string& key) const {
    if (type_ != Type::kObject) return false;
    for (const auto& member : object_) {
      if (member.first == key) return true;
    }
    return false;
  }

  bool AsBool() const {
    Check(Type::kBool);
    return bool_;
  }
  double AsNumber() const {
    Check(Type::kNumber);
    return number_;
  }
  const std::string& AsString() const {
    Check(Type::kString);
    return string_;
  }
  const std::vector<Json>& AsArray() const {
    Check(Type::kArray);
    return array_;
  }
  // Members in file order.
  const std::vector<std::pair<std::string, Json>>& AsObject() const {
    Check(Type::kObject);
    return object_;
  }

  // Object member; throws when absent.
  const Json& operator[](const std::string& key) const {
    for (const auto& [k, v] : AsObject()) {
      if (k == key) return v;
    }
    throw std::runtime_error("json: no member \"" + key + "\"");
  }
  const Json& operator[](size_t i) const { return AsArray().at(i); }
  size_t size() const { return type_ == Type::kObject ? object_.size() : AsArray().size(); }

  static Json Parse(std::string_view text) {
    Parser p{text, 0};
    Json v = p.Value();
    p.SkipSpace();
    if (p.pos != text.size()) p.Fail("trailing characters");
    return v;
  }

 private:
  void Check(Type t) const {
    if (type_ != t) throw std::runtime_error("json: value has another type");
  }

  struct Parser {
    std::string_view s;
    size_t pos;

    [[noreturn]] void Fail(const std::string& what) const {
      throw std::runtime_error("json: " + what + " at byte " + std::to_string(pos));
    }
    void SkipSpace() {
      while (pos < s.size() &&
             (s[pos] == ' ' || s[pos] == '\n' || s[pos] == '\r' || s[pos] == '\t')) {
        ++pos;
      }
    }
    char Peek() {
      SkipSpace();
      if (pos >= s.size()) Fail("unexpected end");
      return s[pos];
    }
    void Expect(char c) {
      if (Peek() != c) Fail(std::string("expected '") + c + "'");
      ++pos;
    }
    void Literal(std::string_view word) {
      if (s.substr(pos, word.size()) != word) Fail("bad literal");
      pos += word.size();
    }

    Json Value() {
      Json v;
      const char c = Peek();
      if (c == '{') {
        v.type_ = Type::kObject;
        ++pos;
        if (Peek() == '}') {
          ++pos;
          return v;
        }
        while (true) {
          if (Peek() != '"') Fail("expected a member name");
          std::string key = String();
          Expect(':');
          v.object_.emplace_back(std::move(key), Value());
          if (Peek() == ',') {
            ++pos;
            continue;
          }
          Expect('}');
          return v;
        }
      }
      if (c == '[') {
        v.type_ = Type::kArray;
        ++pos;
        if (Peek() == ']') {
          ++pos;
          return v;
        }
        while (true) {
          v.array_.push_back(Value());
          if (Peek() == ',') {
            ++pos;
            continue;
          }
          Expect(']');
          return v;
        }
      }
      if (c == '"') {
        v.type_ = Type::kString;
        v.string_ = String();
        return v;
      }
      if (c == 't') {
        Literal("true");
        v.type_ = Type::kBool;
        v.bool_ = true;
        return v;
      }
      if (c == 'f') {
        Literal("false");
        v.type_ = Type::kBool;
        return v;
      }
      if (c == 'n') {
        Literal("null");
        return v;
      }
      v.type_ = Type::kNumber;
      v.number_ = Number();
      return v;
    }

    double Number() {
      const size_t start = pos;
      if (pos < s.size() && (s[pos] == '-' || s[pos] == '+')) ++pos;
      while (pos < s.size() && (std::isdigit(static_cast<unsigned char>(s[pos])) || s[pos] == '.' ||
                                s[pos] == 'e' || s[pos] == 'E' || s[pos] == '-' || s[pos] == '+')) {
        ++pos;
      }
      if (pos == start) Fail("unexpected character");
      const std::string token(s.substr(start, pos - start));
      char* end = nullptr;
      const double d = std::strtod(token.c_str(), &end);
      if (end != token.c_str() + token.size()) Fail("bad number \"" + token + "\"");
      return d;
    }

    std::string String() {
      Expect('"');
      std::string out;
      while (true) {
        if (pos >= s.size()) Fail("unterminated string");
        const char c = s[pos++];
        if (c == '"') return out;
        if (c != '\\') {
          out.push_back(c);
          continue;
        }
        if (pos >= s.size()) Fail("unterminated escape");
        const char e = s[pos++];
        switch (e) {
          case '"':
            out.push_back('"');
            break;
          case '\\':
            out.push_back('\\');
            break;
          case '/':
            out.push_back('/');
            break;
          case 'b':
            out.push_back('\b');
            break;
          case 'f':
            out.push_back('\f');
            break;
          case 'n':
            out.push_back('\n');
            break;
          case 'r':
            out.push_back('\r');
            break;
          case 't':
            out.push_back('\t');
            break;
          case 'u': {
            if (pos + 4 > s.size()) Fail("short \\u escape");
            const unsigned cp = std::stoul(std::string(s.substr(pos, 4)), nullptr, 16);
            pos += 4;
            if (cp < 0x80) {
              out.push_back(static_cast<char>(cp));
            } else if (cp < 0x800) {
              out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
              out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
            } else {
              out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
              out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
              out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
            }
            break;
          }
          default:
            Fail("bad escape");
        }
      }
    }
  };

  Type type_ = Type::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<Json> array_;
  std::vector<std::pair<std::string, Json>> object_;
};

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_JSON_LITE_H_
