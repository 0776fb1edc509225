#include "escape.h"

#include <algorithm>
#include <cstdio>

#include "source.h"

namespace sdf {
namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

// One character of s: its bytes and code point, or a stray byte (invalid).
struct Char {
  std::string_view bytes;
  uint32_t cp;
  bool invalid;
};

template <class F>
void each_char(std::string_view s, F f) {
  for (size_t i = 0; i < s.size();) {
    size_t n = char_length(s, i);
    bool invalid = n == 1 && static_cast<unsigned char>(s[i]) >= 0x80;
    f(Char{s.substr(i, n), invalid ? static_cast<unsigned char>(s[i]) : code_point(s, i), invalid});
    i += n;
  }
}

bool is_control(uint32_t cp) { return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F); }
bool is_bidi_control(uint32_t cp) { return (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069); }

// What a sink for people (a page, a table, a plot) does not show as it is:
// a control character, a bidirectional control, or a byte that is not UTF-8.
bool is_hidden(const Char& c) { return c.invalid || is_control(c.cp) || is_bidi_control(c.cp); }

std::string hex_byte(unsigned char b) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "\\x%02X", b);
  return buf;
}

}  // namespace

std::string terminal_text(std::string_view s) {
  std::string out;
  each_char(s, [&](Char c) {
    if (c.invalid) {
      out += hex_byte(static_cast<unsigned char>(c.bytes[0]));
    } else if (c.cp == '\n' || c.cp == '\r' || c.cp == '\t' || c.cp == 0x1B) {
      out += c.cp == '\n' ? "\\n" : c.cp == '\r' ? "\\r" : c.cp == '\t' ? "\\t" : "\\e";
    } else if (c.cp < 0x80 && is_control(c.cp)) {
      out += hex_byte(static_cast<unsigned char>(c.cp));
    } else if (is_control(c.cp) || is_bidi_control(c.cp)) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "\\u{%04X}", static_cast<unsigned>(c.cp));
      out += buf;
    } else {
      out += c.bytes;
    }
  });
  return out;
}

std::string glsl_comment_text(std::string_view s) {
  std::string out;
  for (char ch : s) {
    auto u = static_cast<unsigned char>(ch);
    if (ch == '\\') out += "\\\\";
    else if (u < 0x20 || u >= 0x7F) out += hex_byte(u);
    else out += ch;
  }
  return out;
}

std::string json_string(std::string_view s) {
  std::string out = "\"";
  each_char(s, [&](Char c) {
    char buf[8];
    if (c.invalid) out += "\\ufffd";
    else if (c.cp == '"' || c.cp == '\\') out += {'\\', static_cast<char>(c.cp)};
    else if (c.cp == '\n') out += "\\n";
    else if (c.cp == '\t') out += "\\t";
    else if (c.cp == '\r') out += "\\r";
    else if (c.cp < 0x20 || c.cp == 0x7F || c.cp == '<' || c.cp == '>' || c.cp == '&' || c.cp == 0x2028 || c.cp == 0x2029) {
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c.cp));
      out += buf;
    } else {
      out += c.bytes;
    }
  });
  return out + "\"";
}

std::string html_text(std::string_view s) {
  std::string out;
  each_char(s, [&](Char c) {
    switch (c.cp) {
      case '&': out += "&amp;"; return;
      case '<': out += "&lt;"; return;
      case '>': out += "&gt;"; return;
      case '"': out += "&quot;"; return;
      case '\'': out += "&#39;"; return;
    }
    bool kept = c.cp == '\t' || c.cp == '\n' || !is_hidden(c);
    out += kept ? c.bytes : kReplacement;
  });
  return out;
}

// s with each control character and stray byte as `bad`, and `quote` as `as`.
static std::string replaced(std::string_view s, std::string_view bad, char quote, std::string_view as) {
  std::string out;
  each_char(s, [&](Char c) {
    if (is_hidden(c)) out += bad;
    else if (c.cp == static_cast<unsigned char>(quote)) out += as;
    else out += c.bytes;
  });
  return out;
}

// A quote as U+2019, not doubled: gnuplot 5.4 ends the string at the second
// of two doubled quotes in a row ('a''''b').
std::string gnuplot_string(std::string_view s) { return "'" + replaced(s, "?", '\'', "\xE2\x80\x99") + "'"; }

std::string gnuplot_datum(std::string_view s) { return "\"" + replaced(s, "?", '"', "'") + "\""; }

std::string csv_field(std::string_view s) {
  std::string text;
  each_char(s, [&](Char c) {
    bool kept = c.cp == '\t' || c.cp == '\n' || c.cp == '\r' || !is_hidden(c);
    text += kept ? c.bytes : kReplacement;
  });
  if (!text.empty() && std::string_view("=+-@\t\r").find(text[0]) != std::string_view::npos) text = "'" + text;
  bool quote = text.find_first_of(",\"\n\r") != std::string::npos ||
               (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!quote) return text;
  std::string out = "\"";
  for (char ch : text) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

std::string markdown_text(std::string_view s) {
  constexpr std::string_view kPunct = "!\"#$%&'()*+,-./:;<=>?@[\\]^_`{|}~";
  std::string out;
  each_char(s, [&](Char c) {
    if (is_hidden(c)) out += kReplacement;
    else if (c.cp < 0x80 && kPunct.find(static_cast<char>(c.cp)) != std::string_view::npos) out += {'\\', static_cast<char>(c.cp)};
    else out += c.bytes;
  });
  return out;
}

std::string markdown_code(std::string_view s) {
  std::string text;
  each_char(s, [&](Char c) { text += is_hidden(c) ? kReplacement : c.bytes; });
  size_t longest = 0, run = 0;
  for (char ch : text) longest = std::max(longest, run = ch == '`' ? run + 1 : 0);
  std::string fence(longest + 1, '`');
  bool pad = !text.empty() && (text.front() == '`' || text.back() == '`');
  return fence + (pad ? " " : "") + text + (pad ? " " : "") + fence;
}

}  // namespace sdf
