#pragma once
// A strict reader of the USD text format (.usda) for tests: the header, layer and prim metadata,
// def / over / class prims, typed attributes (uniform, custom, arrays, .timeSamples, .connect),
// relationships, values (numbers, strings with escapes, tokens, paths, tuples, arrays,
// dictionaries) and comments. Anything else is rejected with the line it was found on, and every
// attribute value is checked against its declared type. Not a composition engine: one layer, as
// written.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ss::test::usda {

struct Value {
  enum Kind { Number, String, Token, Path, Tuple, Array, Dictionary } kind = Number;
  double number = 0;
  bool integer = false;
  std::string text;                                 // String content, Token or Path
  std::vector<Value> items;                         // Tuple and Array elements
  std::vector<std::pair<std::string, Value>> dict;  // Dictionary: "type key" -> value
};

struct Attribute {
  bool custom = false, uniform = false, array = false;
  std::string type, name;
  std::optional<Value> value;
  bool time_sampled = false;
  std::vector<std::pair<double, Value>> samples;
  std::map<std::string, Value> metadata;
};

struct Prim {
  std::string specifier, type, name;
  std::map<std::string, Value> metadata;  // list-edited keys as "prepend apiSchemas"
  std::vector<Attribute> attributes;
  std::map<std::string, std::vector<std::string>> relationships;
  std::vector<Prim> children;

  const Attribute* attribute(std::string_view n) const {
    for (const Attribute& a : attributes)
      if (a.name == n) return &a;
    return nullptr;
  }
  const Prim* child(std::string_view n) const {
    for (const Prim& p : children)
      if (p.name == n) return &p;
    return nullptr;
  }
};

struct Layer {
  std::map<std::string, Value> metadata;
  std::vector<Prim> prims;
  // The prim at an absolute path such as "/Scene/Hair", or nullptr.
  const Prim* find(std::string_view path) const {
    const std::vector<Prim>* level = &prims;
    const Prim* found = nullptr;
    std::size_t at = 1;
    while (at <= path.size()) {
      const std::size_t slash = std::min(path.find('/', at), path.size());
      const std::string_view name = path.substr(at, slash - at);
      found = nullptr;
      for (const Prim& p : *level)
        if (!found && p.name == name) found = &p;
      if (!found) return nullptr;
      level = &found->children;
      at = slash + 1;
    }
    return found;
  }
};

class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

struct Token {
  enum Kind { Punct, Ident, Number, String, Path, End } kind = End;
  std::string text;  // punctuation, identifier, number literal, unescaped string, path
  bool triple = false;
  int line = 0;
};

inline bool ident_start(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
}
inline bool ident_char(char c) {
  return ident_start(c) || std::isdigit(static_cast<unsigned char>(c));
}

// Checks that `s` is well-formed UTF-8 (no overlong forms or surrogates).
inline bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int n = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (n < 0 || i + static_cast<std::size_t>(n) >= s.size()) return false;
    std::uint32_t cp = n == 0 ? c : c & (0x3f >> n);
    for (int k = 1; k <= n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((d >> 6) != 2) return false;
      cp = (cp << 6) | (d & 0x3f);
    }
    if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) ||
        cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
      return false;
    i += static_cast<std::size_t>(n) + 1;
  }
  return true;
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : s_(text) {
    const std::string_view header = "#usda 1.0";
    if (s_.substr(0, header.size()) != header) fail("the layer does not start with #usda 1.0");
    pos_ = header.size();
    if (pos_ < s_.size() && s_[pos_] != '\n' && s_[pos_] != '\r') fail("junk after the header");
  }

  std::vector<Token> run() {
    std::vector<Token> out;
    for (Token t = next(); t.kind != Token::End; t = next()) out.push_back(t);
    Token end;
    end.line = line_;
    out.push_back(end);
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError("line " + std::to_string(line_) + ": " + what);
  }

  void skip_space() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++pos_;
      } else if (c == '#') {
        while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }

  Token next() {
    skip_space();
    Token t;
    t.line = line_;
    if (pos_ >= s_.size()) return t;
    const char c = s_[pos_];
    if (std::string_view("()[]{},=:;").find(c) != std::string_view::npos) {
      t.kind = Token::Punct;
      t.text = std::string(1, c);
      ++pos_;
    } else if (c == '"' || c == '\'') {
      string(t);
    } else if (c == '<') {
      path(t);
    } else if (c == '-' || c == '.' || std::isdigit(static_cast<unsigned char>(c))) {
      number(t);
    } else if (ident_start(c)) {
      identifier(t);
    } else {
      fail(std::string("unexpected character '") + c + "'");
    }
    return t;
  }

  // Identifiers, namespaced (a:b:c) and with a property suffix (.timeSamples, .connect).
  void identifier(Token& t) {
    t.kind = Token::Ident;
    const std::size_t start = pos_;
    while (pos_ < s_.size()) {
      if (ident_char(s_[pos_])) {
        ++pos_;
      } else if ((s_[pos_] == ':' || s_[pos_] == '.') && pos_ + 1 < s_.size() &&
                 ident_start(s_[pos_ + 1])) {
        ++pos_;
      } else {
        break;
      }
    }
    t.text = std::string(s_.substr(start, pos_ - start));
  }

  void number(Token& t) {
    t.kind = Token::Number;
    const std::size_t start = pos_;
    if (s_[pos_] == '-') ++pos_;
    if (s_.substr(pos_, 3) == "inf") {
      pos_ += 3;
    } else {
      std::size_t digits = 0;
      while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_])))
        ++pos_, ++digits;
      if (pos_ < s_.size() && s_[pos_] == '.') {
        ++pos_;
        while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_])))
          ++pos_, ++digits;
      }
      if (digits == 0) fail("malformed number");
      if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
        ++pos_;
        if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
        std::size_t exp = 0;
        while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_])))
          ++pos_, ++exp;
        if (exp == 0) fail("malformed exponent");
      }
    }
    if (pos_ < s_.size() && ident_char(s_[pos_])) fail("malformed number");
    t.text = std::string(s_.substr(start, pos_ - start));
  }

  void path(Token& t) {
    t.kind = Token::Path;
    const std::size_t end = s_.find('>', pos_);
    if (end == std::string_view::npos ||
        s_.substr(pos_, end - pos_).find('\n') != std::string_view::npos)
      fail("unterminated path");
    t.text = std::string(s_.substr(pos_ + 1, end - pos_ - 1));
    pos_ = end + 1;
  }

  void string(Token& t) {
    t.kind = Token::String;
    const char q = s_[pos_];
    t.triple = s_.substr(pos_, 3) == std::string(3, q);
    pos_ += t.triple ? 3 : 1;
    for (;;) {
      if (pos_ >= s_.size()) fail("unterminated string");
      const char c = s_[pos_];
      if (t.triple ? s_.substr(pos_, 3) == std::string(3, q) : c == q) {
        pos_ += t.triple ? 3 : 1;
        break;
      }
      if (c == '\n') {
        if (!t.triple) fail("newline in a string");
        ++line_;
      }
      if (c == '\\') {
        escape(t.text);
        continue;
      }
      t.text += c;
      ++pos_;
    }
    if (!valid_utf8(t.text)) fail("string is not UTF-8");
  }

  void escape(std::string& out) {
    if (pos_ + 1 >= s_.size()) fail("unterminated escape");
    const char e = s_[pos_ + 1];
    pos_ += 2;
    static const std::string_view simple = "\\\"'abfnrtv", meaning = "\\\"'\a\b\f\n\r\t\v";
    if (const auto k = simple.find(e); k != std::string_view::npos) {
      out += meaning[k];
    } else if (e == 'x') {
      int v = 0, n = 0;
      while (n < 2 && pos_ < s_.size() && std::isxdigit(static_cast<unsigned char>(s_[pos_]))) {
        v = v * 16 + std::stoi(std::string(1, s_[pos_++]), nullptr, 16);
        ++n;
      }
      if (n == 0) fail("\\x without hex digits");
      out += static_cast<char>(v);
    } else if (e >= '0' && e <= '7') {
      int v = e - '0', n = 1;
      while (n < 3 && pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '7')
        v = v * 8 + (s_[pos_++] - '0'), ++n;
      out += static_cast<char>(v);
    } else {
      fail(std::string("unknown escape \\") + e);
    }
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

// Number of scalar components of a tuple type, 0 for scalars, -1 for unknown names.
inline int components(const std::string& type, bool* is_matrix, bool* integral, bool* text,
                      bool* boolean) {
  *is_matrix = *integral = *text = *boolean = false;
  static const std::set<std::string> scalars = {"bool",   "uchar", "int",   "uint",   "int64",
                                                "uint64", "half",  "float", "double", "timecode"};
  static const std::set<std::string> texts = {"string", "token", "asset"};
  if (texts.count(type)) return *text = true, 0;
  if (scalars.count(type)) {
    *boolean = type == "bool";
    *integral = type.find("int") != std::string::npos || type == "uchar" || *boolean;
    return 0;
  }
  if (type == "matrix2d" || type == "matrix3d" || type == "matrix4d" || type == "frame4d") {
    *is_matrix = true;
    return type == "matrix2d" ? 2 : type == "matrix3d" ? 3 : 4;
  }
  static const std::vector<std::string> roles = {"double", "float",  "half",  "int",      "point",
                                                 "normal", "vector", "color", "texCoord", "quat"};
  for (const std::string& role : roles) {
    if (type.rfind(role, 0) != 0) continue;
    const std::string rest = type.substr(role.size());
    if (role == "quat") return (rest == "d" || rest == "f" || rest == "h") ? 4 : -1;
    if (rest.size() < 1 || rest[0] < '2' || rest[0] > '4') continue;
    const std::string suffix = rest.substr(1);
    const bool plain = role == "double" || role == "float" || role == "half" || role == "int";
    if (plain ? !suffix.empty() : (suffix != "d" && suffix != "f" && suffix != "h")) continue;
    *integral = role == "int";
    return rest[0] - '0';
  }
  return -1;
}

class Parser {
 public:
  explicit Parser(std::vector<Token> tokens) : t_(std::move(tokens)) {}

  Layer layer() {
    Layer l;
    if (is("(")) metadata_block(l.metadata, true);
    std::set<std::string> names;
    while (!at_end()) {
      l.prims.push_back(prim());
      if (!names.insert(l.prims.back().name).second)
        fail("two root prims named " + l.prims.back().name);
    }
    return l;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError("line " + std::to_string(peek().line) + ": " + what +
                     (peek().text.empty() ? "" : " near '" + peek().text + "'"));
  }
  const Token& peek(std::size_t ahead = 0) const { return t_[std::min(i_ + ahead, t_.size() - 1)]; }
  bool at_end() const { return peek().kind == Token::End; }
  bool is(std::string_view punct) const {
    return peek().kind == Token::Punct && peek().text == punct;
  }
  bool is_word(std::string_view w) const { return peek().kind == Token::Ident && peek().text == w; }
  Token take() { return t_[i_ < t_.size() - 1 ? i_++ : i_]; }
  void expect(std::string_view punct) {
    if (!is(punct)) fail("expected '" + std::string(punct) + "'");
    ++i_;
  }
  std::string ident() {
    if (peek().kind != Token::Ident) fail("expected an identifier");
    return take().text;
  }
  static bool plain_identifier(const std::string& s) {
    if (s.empty() || !ident_start(s[0])) return false;
    for (char c : s)
      if (!ident_char(c)) return false;
    return true;
  }
  static bool namespaced(const std::string& s) {
    std::size_t at = 0;
    for (;;) {
      const std::size_t colon = s.find(':', at);
      if (!plain_identifier(s.substr(at, colon - at))) return false;
      if (colon == std::string::npos) return true;
      at = colon + 1;
    }
  }

  // ( entries ), entries separated by newlines or ';'. A bare string is the doc.
  void metadata_block(std::map<std::string, Value>& out, bool layer) {
    expect("(");
    while (!is(")")) {
      if (at_end()) fail("unterminated metadata");
      if (is(";")) {
        ++i_;
        continue;
      }
      if (peek().kind == Token::String) {
        Value v;
        v.kind = Value::String;
        v.text = take().text;
        out["doc"] = v;
        continue;
      }
      std::string key = ident();
      static const std::set<std::string> list_ops = {"prepend", "append", "delete", "add",
                                                     "reorder"};
      if (!layer && list_ops.count(key)) key += " " + ident();
      if (!plain_identifier(key.substr(key.find(' ') + 1))) fail("bad metadata key");
      expect("=");
      out[key] = value();
    }
    expect(")");
  }

  Prim prim() {
    Prim p;
    p.specifier = ident();
    if (p.specifier != "def" && p.specifier != "over" && p.specifier != "class")
      fail("expected def, over or class");
    if (peek().kind == Token::Ident) p.type = take().text;
    if (!p.type.empty() && !plain_identifier(p.type)) fail("bad prim type name");
    if (peek().kind != Token::String || peek().triple) fail("expected the prim name in quotes");
    p.name = take().text;
    if (!plain_identifier(p.name)) fail("prim name '" + p.name + "' is not an identifier");
    if (is("(")) metadata_block(p.metadata, false);
    expect("{");
    std::set<std::string> names;
    while (!is("}")) {
      if (at_end()) fail("unterminated prim " + p.name);
      if (is(";")) {
        ++i_;
        continue;
      }
      if (is_word("def") || is_word("over") || is_word("class")) {
        p.children.push_back(prim());
        if (!names.insert(p.children.back().name).second)
          fail("two children named " + p.children.back().name);
      } else if (is_word("rel")) {
        relationship(p);
      } else {
        attribute(p);
      }
    }
    expect("}");
    return p;
  }

  void relationship(Prim& p) {
    ++i_;
    const std::string name = ident();
    if (!namespaced(name)) fail("bad relationship name");
    auto& targets = p.relationships[name];
    if (!is("=")) return;
    ++i_;
    if (is("[")) {
      ++i_;
      while (!is("]")) {
        if (peek().kind != Token::Path) fail("expected a target path");
        targets.push_back(take().text);
        if (!is("]")) expect(",");
      }
      ++i_;
    } else if (peek().kind == Token::Path) {
      targets.push_back(take().text);
    } else if (!is_word("None")) {
      fail("expected a target path");
    } else {
      ++i_;
    }
  }

  void attribute(Prim& p) {
    Attribute a;
    if (is_word("custom")) a.custom = (++i_, true);
    if (is_word("uniform") || is_word("varying")) a.uniform = take().text == "uniform";
    a.type = ident();
    bool m, integral, text, boolean;
    if (components(a.type, &m, &integral, &text, &boolean) < 0)
      fail("unknown attribute type " + a.type);
    if (is("[")) {
      ++i_;
      expect("]");
      a.array = true;
    }
    std::string name = ident();
    const std::size_t dot = name.find('.');
    const std::string suffix = dot == std::string::npos ? "" : name.substr(dot + 1);
    name = name.substr(0, dot);
    if (!namespaced(name)) fail("bad attribute name " + name);
    if (!suffix.empty() && suffix != "timeSamples" && suffix != "connect")
      fail("unknown property suffix ." + suffix);
    a.name = name;
    if (is("=")) {
      ++i_;
      if (suffix == "timeSamples") {
        a.time_sampled = true;
        samples(a);
      } else if (suffix == "connect") {
        if (peek().kind != Token::Path) fail("expected a connection path");
        ++i_;
      } else {
        a.value = value();
        check_type(a, *a.value);
      }
    }
    if (is("(")) metadata_block(a.metadata, false);
    for (const Attribute& other : p.attributes)
      if (other.name == a.name && other.time_sampled == a.time_sampled)
        fail("attribute " + a.name + " declared twice");
    p.attributes.push_back(std::move(a));
  }

  void samples(Attribute& a) {
    expect("{");
    while (!is("}")) {
      if (peek().kind != Token::Number) fail("expected a time code");
      const double time = std::stod(take().text);
      expect(":");
      Value v = value();
      if (!(v.kind == Value::Token && v.text == "None")) check_type(a, v);
      if (!a.samples.empty() && !(time > a.samples.back().first)) fail("time samples out of order");
      a.samples.emplace_back(time, std::move(v));
      if (!is("}")) expect(",");
    }
    expect("}");
  }

  Value value() {
    Value v;
    const Token& t = peek();
    if (t.kind == Token::Number) {
      v.kind = Value::Number;
      const std::string s = take().text;
      v.integer = s.find_first_of(".eEn") == std::string::npos;  // "inf" / "nan" not integral
      v.number = s == "inf" ? INFINITY : s == "-inf" ? -INFINITY : std::stod(s);
    } else if (t.kind == Token::String) {
      v.kind = Value::String;
      v.text = take().text;
    } else if (t.kind == Token::Path) {
      v.kind = Value::Path;
      v.text = take().text;
    } else if (t.kind == Token::Ident) {
      v.kind = Value::Token;
      v.text = take().text;
      static const std::set<std::string> words = {"None", "true", "false", "nan", "inf"};
      if (!words.count(v.text)) fail("unexpected word " + v.text + " in a value");
      if (v.text == "nan" || v.text == "inf") v.kind = Value::Number, v.number = NAN;
    } else if (is("(") || is("[")) {
      const bool tuple = is("(");
      v.kind = tuple ? Value::Tuple : Value::Array;
      ++i_;
      const std::string close = tuple ? ")" : "]";
      while (!is(close)) {
        v.items.push_back(value());
        if (!is(close)) expect(",");
      }
      ++i_;
      if (tuple && v.items.empty()) fail("empty tuple");
    } else if (is("{")) {
      dictionary(v);
    } else {
      fail("expected a value");
    }
    return v;
  }

  void dictionary(Value& v) {
    v.kind = Value::Dictionary;
    expect("{");
    while (!is("}")) {
      if (is(";")) {
        ++i_;
        continue;
      }
      const std::string type = ident();
      bool m, integral, text, boolean;
      if (type != "dictionary" && components(type, &m, &integral, &text, &boolean) < 0)
        fail("unknown type " + type + " in a dictionary");
      std::string array;
      if (is("[")) {
        ++i_;
        expect("]");
        array = "[]";
      }
      std::string key;
      if (peek().kind == Token::String)
        key = take().text;
      else
        key = ident();
      expect("=");
      Value item = value();
      if (type != "dictionary") {
        Attribute probe;
        probe.type = type;
        probe.array = !array.empty();
        check_type(probe, item);
      } else if (item.kind != Value::Dictionary) {
        fail("a dictionary entry needs a dictionary value");
      }
      v.dict.emplace_back(type + array + " " + key, std::move(item));
    }
    expect("}");
  }

  void check_type(const Attribute& a, const Value& v) const {
    if (a.array) {
      if (v.kind != Value::Array) fail(a.type + "[] " + a.name + " needs an array");
      for (const Value& item : v.items) check_element(a, item);
    } else {
      check_element(a, v);
    }
  }

  void check_element(const Attribute& a, const Value& v) const {
    bool matrix, integral, text, boolean;
    const int n = components(a.type, &matrix, &integral, &text, &boolean);
    auto scalar = [&](const Value& x) {
      if (boolean && x.kind == Value::Token && (x.text == "true" || x.text == "false")) return;
      if (x.kind != Value::Number || (integral && !x.integer))
        fail("value of " + a.name + " does not fit " + a.type);
    };
    if (text) {
      if (v.kind != Value::String) fail(a.name + " (" + a.type + ") needs a string");
    } else if (n == 0) {
      scalar(v);
    } else if (matrix) {
      if (v.kind != Value::Tuple || static_cast<int>(v.items.size()) != n)
        fail(a.name + " needs " + std::to_string(n) + " rows");
      for (const Value& row : v.items) {
        if (row.kind != Value::Tuple || static_cast<int>(row.items.size()) != n)
          fail(a.name + " needs rows of " + std::to_string(n));
        for (const Value& x : row.items) scalar(x);
      }
    } else {
      if (v.kind != Value::Tuple || static_cast<int>(v.items.size()) != n)
        fail(a.name + " needs tuples of " + std::to_string(n));
      for (const Value& x : v.items) scalar(x);
    }
  }

  std::vector<Token> t_;
  std::size_t i_ = 0;
};

}  // namespace detail

// Parses a whole layer; throws ParseError ("line N: ...") for anything outside the grammar.
inline Layer parse(std::string_view text) {
  return detail::Parser(detail::Lexer(text).run()).layer();
}

}  // namespace ss::test::usda
