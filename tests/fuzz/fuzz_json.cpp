// Fuzz target: `sdfc check --format json`'s escaping (render_diagnostic_json,
// compiler/diagnostics.h). The input's first line is the file name, the rest
// the scene: both are outside text that reaches the JSON. Every line of the
// output must be one JSON object (RFC 8259, with strictly valid UTF-8 and no
// raw control character, checked by the small validator below, which
// decodes its strings), its "message" must decode back to the diagnostic's
// message and its "file" to the file name, wherever those are valid UTF-8
// (where they are not, each bad byte is U+FFFD and only validity is checked).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "compile.h"

namespace {

// A JSON reader over one line: validates and decodes the strings, keeping
// the top-level object's string members.
struct Json {
  std::string_view s;
  size_t i = 0;
  std::map<std::string, std::string> top;

  bool eat(char c) { return i < s.size() && s[i] == c ? (++i, true) : false; }
  void space() { while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i; }
  static void put(uint32_t cp, std::string& out) {
    if (cp < 0x80) out += char(cp);
    else if (cp < 0x800) out += {char(0xC0 | cp >> 6), char(0x80 | (cp & 0x3F))};
    else if (cp < 0x10000) out += {char(0xE0 | cp >> 12), char(0x80 | (cp >> 6 & 0x3F)), char(0x80 | (cp & 0x3F))};
    else out += {char(0xF0 | cp >> 18), char(0x80 | (cp >> 12 & 0x3F)), char(0x80 | (cp >> 6 & 0x3F)), char(0x80 | (cp & 0x3F))};
  }
  // One strictly valid UTF-8 sequence at i (no overlong form, surrogate or
  // code point past U+10FFFF), appended to out.
  bool utf8(std::string& out) {
    auto b = [&](size_t k) { return static_cast<unsigned char>(s[i + k]); };
    unsigned char c = b(0);
    int n = c < 0x80 ? 1 : (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    uint32_t cp = n == 1 ? c : c & (0x7F >> n);
    for (int k = 1; k < n; ++k) {
      if ((b(k) & 0xC0) != 0x80) return false;
      cp = cp << 6 | (b(k) & 0x3F);
    }
    static const uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    out.append(s.substr(i, size_t(n)));
    i += size_t(n);
    return true;
  }
  bool hex4(uint32_t& v) {
    if (i + 4 > s.size()) return false;
    v = 0;
    for (int k = 0; k < 4; ++k) {
      char c = s[i++];
      int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
      if (d < 0) return false;
      v = v << 4 | uint32_t(d);
    }
    return true;
  }
  bool escape(std::string& out) {
    if (i >= s.size()) return false;
    char c = s[i++];
    static const std::string_view kFrom = "\"\\/bfnrt", kTo = "\"\\/\b\f\n\r\t";
    if (size_t k = kFrom.find(c); k != std::string_view::npos) return out += kTo[k], true;
    uint32_t v, lo;
    if (c != 'u' || !hex4(v)) return false;
    if (v >= 0xDC00 && v <= 0xDFFF) return false;
    if (v >= 0xD800 && v <= 0xDBFF) {
      if (!eat('\\') || !eat('u') || !hex4(lo) || lo < 0xDC00 || lo > 0xDFFF) return false;
      v = 0x10000 + ((v - 0xD800) << 10) + (lo - 0xDC00);
    }
    put(v, out);
    return true;
  }
  bool string(std::string& out) {
    if (!eat('"')) return false;
    while (i < s.size() && s[i] != '"') {
      if (static_cast<unsigned char>(s[i]) < 0x20) return false;
      if (eat('\\') ? !escape(out) : !utf8(out)) return false;
    }
    return eat('"');
  }
  bool number() {
    size_t start = i;
    eat('-');
    if (eat('0')) {
    } else if (i < s.size() && s[i] >= '1' && s[i] <= '9') {
      while (i < s.size() && isdigit(static_cast<unsigned char>(s[i]))) ++i;
    } else return false;
    if (eat('.')) {
      size_t d = i;
      while (i < s.size() && isdigit(static_cast<unsigned char>(s[i]))) ++i;
      if (i == d) return false;
    }
    if (eat('e') || eat('E')) {
      if (!eat('+')) eat('-');
      size_t d = i;
      while (i < s.size() && isdigit(static_cast<unsigned char>(s[i]))) ++i;
      if (i == d) return false;
    }
    return i > start;
  }
  bool word(std::string_view w) { return s.substr(i).starts_with(w) ? (i += w.size(), true) : false; }
  bool value(int depth, std::string* str = nullptr) {
    space();
    if (depth > 64 || i >= s.size()) return false;
    std::string scratch;
    bool ok;
    if (s[i] == '"') ok = string(str ? *str : scratch);
    else if (s[i] == '{') ok = members(depth, '{', '}');
    else if (s[i] == '[') ok = members(depth, '[', ']');
    else ok = word("true") || word("false") || word("null") || number();
    space();
    return ok;
  }
  // An object's members or an array's elements; at depth 0 the object's
  // string members go to top.
  bool members(int depth, char open, char close) {
    eat(open);
    space();
    if (eat(close)) return true;
    do {
      space();
      std::string key, text;
      if (open == '{' && (!string(key) || (space(), !eat(':')))) return false;
      bool is_string = (space(), i < s.size() && s[i] == '"');
      if (!value(depth + 1, &text)) return false;
      if (depth == 0 && open == '{' && is_string) top[key] = text;
    } while (eat(','));
    return eat(close);
  }
  bool document() {
    space();
    if (i >= s.size() || s[i] != '{') return false;
    return value(0) && i == s.size();
  }
};

bool valid_utf8(std::string_view text) {
  Json j{.s = text};
  std::string out;
  while (j.i < text.size())
    if (!j.utf8(out)) return false;
  return true;
}

void fail(const char* what, const std::string& line, const std::string& name, const std::string& text) {
  std::fprintf(stderr, "%s\n--- line\n%s\n--- name\n%s\n--- scene\n%s\n", what, line.c_str(), name.c_str(), text.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  size_t nl = input.find('\n');
  std::string name(nl == std::string_view::npos ? input : input.substr(0, nl));
  std::string text(nl == std::string_view::npos ? std::string_view() : input.substr(nl + 1));
  if (name.empty()) name = "scene.sdf";
  sdf::Compilation c = sdf::compile(name, text);
  for (const sdf::Diagnostic& d : c.diags.all()) {
    std::string line = sdf::render_diagnostic_json(*c.source, d);
    if (line.empty() || line.back() != '\n' || line.find('\n') != line.size() - 1)
      fail("not one line", line, name, text);
    line.pop_back();
    Json j{.s = line};
    if (!j.document()) fail("not valid JSON", line, name, text);
    if (valid_utf8(d.message) && j.top["message"] != d.message) fail("the message decodes differently", line, name, text);
    if (valid_utf8(name) && c.source->file_index(d.span.begin) == 0 && j.top["file"] != name)
      fail("the file name decodes differently", line, name, text);
  }
  return 0;
}
