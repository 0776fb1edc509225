#include "lexer.h"

#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace sdf {

const char* tok_name(Tok t) {
  switch (t) {
    case Tok::Eof: return "the end of the file";
    case Tok::Newline: return "a line break";
    case Tok::Number: return "a number";
    case Tok::Ident: return "a name";
    case Tok::String: return "a string";
    case Tok::LParen: return "'('";
    case Tok::RParen: return "')'";
    case Tok::LBrace: return "'{'";
    case Tok::RBrace: return "'}'";
    case Tok::LBracket: return "'['";
    case Tok::RBracket: return "']'";
    case Tok::Comma: return "','";
    case Tok::Colon: return "':'";
    case Tok::Semicolon: return "';'";
    case Tok::Assign: return "'='";
    case Tok::Plus: return "'+'";
    case Tok::Minus: return "'-'";
    case Tok::Star: return "'*'";
    case Tok::Slash: return "'/'";
    case Tok::Dot: return "'.'";
    case Tok::DotDot: return "'..'";
    case Tok::Arrow: return "'->'";
    case Tok::KwLet: return "'let'";
    case Tok::KwFn: return "'fn'";
    case Tok::KwParam: return "'param'";
    case Tok::KwIn: return "'in'";
    case Tok::KwFor: return "'for'";
    case Tok::KwScene: return "'scene'";
    case Tok::KwCamera: return "'camera'";
    case Tok::KwLight: return "'light'";
    case Tok::KwMaterial: return "'material'";
    case Tok::KwBackground: return "'background'";
    case Tok::KwRender: return "'render'";
    case Tok::KwImport: return "'import'";
    case Tok::Less: return "'<'";
    case Tok::LessEq: return "'<='";
    case Tok::Greater: return "'>'";
    case Tok::GreaterEq: return "'>='";
    case Tok::EqEq: return "'=='";
    case Tok::NotEq: return "'!='";
    case Tok::KwAnd: return "'and'";
    case Tok::KwOr: return "'or'";
    case Tok::KwNot: return "'not'";
    case Tok::KwIf: return "'if'";
    case Tok::KwThen: return "'then'";
    case Tok::KwElse: return "'else'";
    case Tok::KwFix: return "'fix'";
  }
  return "?";
}

namespace {

struct Keyword { std::string_view text; Tok tok; };
constexpr Keyword kKeywords[] = {
    {"let", Tok::KwLet}, {"fn", Tok::KwFn}, {"param", Tok::KwParam}, {"in", Tok::KwIn},
    {"for", Tok::KwFor}, {"scene", Tok::KwScene}, {"camera", Tok::KwCamera}, {"light", Tok::KwLight},
    {"material", Tok::KwMaterial}, {"background", Tok::KwBackground}, {"render", Tok::KwRender},
    {"import", Tok::KwImport},
    {"and", Tok::KwAnd}, {"or", Tok::KwOr}, {"not", Tok::KwNot}, {"if", Tok::KwIf}, {"then", Tok::KwThen},
    {"else", Tok::KwElse},
    {"fix", Tok::KwFix},
};

}  // namespace

std::vector<std::string_view> keyword_texts() {
  std::vector<std::string_view> words;
  for (const Keyword& k : kKeywords) words.push_back(k.text);
  return words;
}

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_ident(char c) { return is_ident_start(c) || is_digit(c); }

bool ends_expression(Tok t) {
  return t == Tok::Number || t == Tok::Ident || t == Tok::RParen || t == Tok::RBracket || t == Tok::RBrace;
}

// Characters that look like something the language has, or show as nothing.
// An operator lookalike stands in for the operator it looks like (Eof: for
// none), so the parser reads on as meant and one mistake is one error.
struct Lookalike { uint32_t cp; const char* name; const char* hint; Tok stand_in; };
constexpr Lookalike kLookalikes[] = {
    {0x00A0, "a no-break space", "use a plain space", Tok::Eof},
    {0x200B, "an invisible zero width space", "delete it", Tok::Eof},
    {0x200C, "an invisible zero width non-joiner", "delete it", Tok::Eof},
    {0x200D, "an invisible zero width joiner", "delete it", Tok::Eof},
    {0x2060, "an invisible word joiner", "delete it", Tok::Eof},
    {0xFEFF, "a byte order mark", "one is allowed only at the very start of the file", Tok::Eof},
    {0x2212, "a minus sign", "write '-'", Tok::Minus},
    {0x2013, "an en dash", "write '-'", Tok::Minus},
    {0x2014, "an em dash", "write '-'", Tok::Minus},
    {0x00D7, "a multiplication sign", "write '*'", Tok::Star},
    {0x00F7, "a division sign", "write '/'", Tok::Slash},
    {0x2215, "a division slash", "write '/'", Tok::Slash},
};

const Lookalike* lookalike(uint32_t cp) {
  for (const Lookalike& l : kLookalikes)
    if (l.cp == cp) return &l;
  return nullptr;
}

// Hints for ASCII characters the language does not use.
struct AsciiHint { char c; const char* hint; };
constexpr AsciiHint kAsciiHints[] = {
    {'#', "comments start with '//'"},
    {'^', "there is no power operator: use pow(x, y)"},
};

// Operators of C and GLSL that sdfc spells otherwise: the message says
// there is no such operator, the help what to write. '&' and '|' take their
// doubled form and stand in for 'and' and 'or' (stand_in); their fix-it
// depends on the operands' types, which the checker sees
// (Checker::c_operator): 'and' between conditions, intersect(a, b) between
// shapes. '!' has no fix-it: where it stands, 'not' may not parse
// ('a - not b').
struct OperatorHint { char c; const char* help; Tok stand_in; };
constexpr OperatorHint kOperatorHints[] = {
    {'?', "write select(c, a, b) or 'if c then a else b'", Tok::Eof},
    {'%', "use mod(x, y)", Tok::Eof},
    {'&', "write 'and' between conditions, intersect(a, b) between shapes", Tok::KwAnd},
    {'|', "write 'or' between conditions, union(a, b) between shapes", Tok::KwOr},
    {'!', "write 'not' before a condition, as in 'not (x > 0)'", Tok::Eof},
};

const OperatorHint* operator_hint(char c) {
  for (const OperatorHint& h : kOperatorHints)
    if (h.c == c) return &h;
  return nullptr;
}

// "'λ' (U+03BB): only ASCII ...", "'#': comments start with '//'",
// "control character 0x07".
std::string describe_char(std::string_view text, size_t i) {
  uint32_t cp = code_point(text, i);
  char buf[16];
  if (cp < 0x20 || cp == 0x7F) {
    std::snprintf(buf, sizeof buf, "0x%02X", static_cast<unsigned>(cp));
    return std::string("control character ") + buf;
  }
  if (cp < 0x80) {
    std::string what = std::string("'") + text[i] + "'";
    for (const AsciiHint& h : kAsciiHints)
      if (h.c == text[i]) what += std::string(": ") + h.hint;
    return what;
  }
  std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(cp));
  if (const Lookalike* l = lookalike(cp)) return std::string(buf) + " (" + l->name + "): " + l->hint;
  return "'" + std::string(text.substr(i, char_length(text, i))) + "' (" + buf +
         "): outside comments a scene is ASCII (names are letters, digits and '_')";
}

class Lexer {
 public:
  Lexer(std::string_view text, DiagSink& sink, LexLimits limits)
      : text_(text), sink_(sink), limits_(limits) {}

  std::vector<Token> run() {
    while (true) {
      skip_space_and_comments();
      if (pos_ >= text_.size()) break;
      if (text_[pos_] == '\n') { newline(); continue; }
      lex_token();
      line_start_ = false;
    }
    // "found the end of the file" points just past the last token
    uint32_t end = 0;
    for (auto it = tokens_.rbegin(); it != tokens_.rend(); ++it)
      if (it->kind != Tok::Newline) { end = it->span.end; break; }
    tokens_.push_back({Tok::Eof, {end, end}, text_.substr(end, 0), 0});
    return std::move(tokens_);
  }

 private:
  uint32_t at() const { return static_cast<uint32_t>(pos_); }

  void push(Tok kind, uint32_t begin, uint32_t end, double number = 0) {
    tokens_.push_back({kind, {begin, end}, text_.substr(begin, end - begin), number});
    switch (kind) {
      case Tok::LParen: case Tok::LBracket: case Tok::LBrace: brackets_.push_back(kind); break;
      case Tok::RParen: case Tok::RBracket: case Tok::RBrace: if (!brackets_.empty()) brackets_.pop_back(); break;
      default: break;
    }
  }

  // A line break is a separator after a token that can end an expression,
  // at the top level or directly inside braces.
  void newline() {
    bool significant = !tokens_.empty() && ends_expression(tokens_.back().kind) &&
                       (brackets_.empty() || brackets_.back() == Tok::LBrace);
    if (significant) push(Tok::Newline, at(), at() + 1);
    ++pos_;
    line_start_ = true;
  }

  void skip_space_and_comments() {
    while (pos_ < text_.size()) {
      char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') { ++pos_; continue; }
      if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
        continue;
      }
      if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        uint32_t start = at();
        size_t close = text_.find("*/", pos_ + 2);
        if (close == std::string_view::npos) {
          sink_.report(DiagId::E0102, {start, start + 2}, "unterminated comment: '/*' has no closing '*/'");
          pos_ = text_.size();
          return;
        }
        // A block comment that spans lines still separates statements.
        bool had_newline = text_.substr(pos_, close - pos_).find('\n') != std::string_view::npos;
        pos_ = close + 2;
        if (had_newline) { --pos_; newline(); }
        continue;
      }
      return;
    }
  }

  static bool starts_statement(Tok t) {
    return t == Tok::KwLet || t == Tok::KwFix || t == Tok::KwFn || t == Tok::KwParam || t == Tok::KwScene || t == Tok::KwCamera ||
           t == Tok::KwLight || t == Tok::KwMaterial || t == Tok::KwBackground || t == Tok::KwRender ||
           t == Tok::KwImport;
  }

  // A statement keyword first on its line never continues an expression:
  // the line before is over, and a '(' or '[' left open there is abandoned,
  // so one missing ')' gives one error instead of swallowing the file.
  void statement_at_line_start() {
    if (!line_start_ || tokens_.empty()) return;
    Tok last = tokens_.back().kind;
    if (last == Tok::Newline || last == Tok::Semicolon) return;
    while (!brackets_.empty() && brackets_.back() != Tok::LBrace) brackets_.pop_back();
    uint32_t end = tokens_.back().span.end;
    tokens_.push_back({Tok::Newline, {end, end}, text_.substr(end, 0), 0});
  }

  // 'then' and 'else' never start a statement, so a line break before one
  // continues the expression: `if c then a` on one line, `else b` on the
  // next, is one if.
  void continue_line() {
    while (!tokens_.empty() && tokens_.back().kind == Tok::Newline) tokens_.pop_back();
  }

  void lex_token() {
    uint32_t start = at();
    char c = text_[pos_];
    if (is_digit(c) || (c == '.' && pos_ + 1 < text_.size() && is_digit(text_[pos_ + 1]))) return lex_number();
    if (is_ident_start(c)) return lex_ident();
    if (c == '"') return lex_string();
    auto single = [&](Tok t) { ++pos_; push(t, start, at()); };
    // t2 when the next character is `second` ("<=", "=="), else t1 ("<", "=")
    auto pair = [&](char second, Tok t2, Tok t1) {
      bool two = pos_ + 1 < text_.size() && text_[pos_ + 1] == second;
      pos_ += two ? 2 : 1;
      push(two ? t2 : t1, start, at());
    };
    switch (c) {
      case '(': return single(Tok::LParen);
      case ')': return single(Tok::RParen);
      case '{': return single(Tok::LBrace);
      case '}': return single(Tok::RBrace);
      case '[': return single(Tok::LBracket);
      case ']': return single(Tok::RBracket);
      case ',': return single(Tok::Comma);
      case ':': return single(Tok::Colon);
      case ';': return single(Tok::Semicolon);
      case '=': return pair('=', Tok::EqEq, Tok::Assign);
      case '<': return pair('=', Tok::LessEq, Tok::Less);
      case '>': return pair('=', Tok::GreaterEq, Tok::Greater);
      case '!':
        if (pos_ + 1 < text_.size() && text_[pos_ + 1] == '=') { pos_ += 2; push(Tok::NotEq, start, at()); return; }
        break;  // a '!' alone is not an operator: the language writes 'not'
      case '+': return single(Tok::Plus);
      case '-':
        if (pos_ + 1 < text_.size() && text_[pos_ + 1] == '>') { pos_ += 2; push(Tok::Arrow, start, at()); return; }
        return single(Tok::Minus);
      case '*': return single(Tok::Star);
      case '/': return single(Tok::Slash);
      case '.':
        if (pos_ + 1 < text_.size() && text_[pos_ + 1] == '.') { pos_ += 2; push(Tok::DotDot, start, at()); return; }
        return single(Tok::Dot);
      default: break;
    }
    unexpected_char();
  }

  // One E0101 for a run of characters that cannot start a token: what the
  // first one is, and what to write instead where that is clear.
  // '?', '%', '&&', '||', '!': one error each, with the help line.
  bool operator_char() {
    const OperatorHint* h = operator_hint(text_[pos_]);
    if (!h) return false;
    uint32_t start = at();
    char c = text_[pos_++];
    if ((c == '&' || c == '|') && pos_ < text_.size() && text_[pos_] == c) ++pos_;
    if (c == '!' && pos_ < text_.size() && text_[pos_] == '=') return (pos_ = start, false);  // '!=': not a hint of ours
    std::string op(text_.substr(start, at() - start));
    Diagnostic* d = sink_.report(DiagId::E0101, {start, at()}, "unexpected character '" + op + "': there is no '" + op + "' operator");
    if (d) d->help = h->help;
    if (h->stand_in != Tok::Eof) push(h->stand_in, start, at());
    return true;
  }

  void unexpected_char() {
    if (operator_char() || scheme_vector()) return;
    uint32_t start = at();
    std::string what = describe_char(text_, pos_);
    const Lookalike* like = lookalike(code_point(text_, pos_));
    pos_ += char_length(text_, pos_);
    if (like && like->stand_in != Tok::Eof) {
      sink_.report(DiagId::E0101, {start, at()}, "unexpected character " + what);
      push(like->stand_in, start, at());
      return;
    }
    while (pos_ < text_.size() && !starts_token_or_space(text_[pos_])) pos_ += char_length(text_, pos_);
    sink_.report(DiagId::E0101, {start, at()}, "unexpected character " + what);
  }

  // libfive's '#[0 0 0]': one E0101 for the whole vector, which is skipped.
  bool scheme_vector() {
    if (text_.substr(pos_, 2) != "#[") return false;
    uint32_t start = at();
    size_t close = text_.find_first_of("]\n", pos_);
    pos_ = close != std::string_view::npos && text_[close] == ']' ? close + 1 : pos_ + 2;
    Diagnostic* d = sink_.report(DiagId::E0101, {start, at()}, "unexpected character '#': '#[x y z]' is libfive's vector");
    if (d) d->help = "write vec3(x, y, z), the components apart with commas";
    return true;
  }

  static bool starts_token_or_space(char c) {
    return is_ident(c) || std::string_view(" \t\r\n\f\v(){}[],:;=+-*/.\"<>").find(c) != std::string_view::npos;
  }

  bool too_long(uint32_t start, const char* what) {
    if (pos_ - start <= limits_.max_token_length) return false;
    sink_.report(DiagId::E0105, {start, at()},
                 std::string(what) + " is " + std::to_string(pos_ - start) + " characters long; the token length limit is " +
                     std::to_string(limits_.max_token_length));
    return true;
  }

  void lex_number() {
    uint32_t start = at();
    while (pos_ < text_.size() && is_digit(text_[pos_])) ++pos_;
    // "0..6" is a range: the '.' belongs to '..', not to the number.
    if (pos_ < text_.size() && text_[pos_] == '.' && !(pos_ + 1 < text_.size() && text_[pos_ + 1] == '.')) {
      ++pos_;
      while (pos_ < text_.size() && is_digit(text_[pos_])) ++pos_;
      if (second_point(start)) return;
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      size_t save = pos_;
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      if (pos_ < text_.size() && is_digit(text_[pos_])) {
        while (pos_ < text_.size() && is_digit(text_[pos_])) ++pos_;
      } else {
        pos_ = save + 1;
        while (pos_ < text_.size() && is_ident(text_[pos_])) ++pos_;
        sink_.report(DiagId::E0103, {start, at()}, "malformed number: the exponent has no digits");
        push(Tok::Number, start, at());  // a stand-in, so the parser sees no gap
        return;
      }
    }
    if (pos_ < text_.size() && is_ident(text_[pos_])) {
      uint32_t digits = at();
      while (pos_ < text_.size() && is_ident(text_[pos_])) ++pos_;
      suffixed_number(start, digits);
      return;
    }
    if (too_long(start, "this number")) {
      push(Tok::Number, start, at());
      return;
    }
    std::string_view s = text_.substr(start, pos_ - start);
    push(Tok::Number, start, at(), literal_value(s, {start, at()}));
  }

  // 1.5.2: a second '.' and digits after a number's fraction, one E0103
  // for the whole run.
  bool second_point(uint32_t start) {
    if (!(pos_ + 1 < text_.size() && text_[pos_] == '.' && is_digit(text_[pos_ + 1]))) return false;
    while (pos_ + 1 < text_.size() && text_[pos_] == '.' && is_digit(text_[pos_ + 1])) {
      ++pos_;
      while (pos_ < text_.size() && is_digit(text_[pos_])) ++pos_;
    }
    std::string s(text_.substr(start, pos_ - start));
    Diagnostic* d = sink_.report(DiagId::E0103, {start, at()}, "malformed number '" + s + "': a number has one '.'");
    if (d) d->help = "write one number, as " + s.substr(0, s.find('.', s.find('.') + 1)) +
                     ", or a vector's components apart, as vec3(x, y, z)";
    push(Tok::Number, start, at());
    return true;
  }

  // 1.0f, 90deg: a number with letters after it. A type suffix (C's f, u,
  // lf) is dropped by the fix-it; degrees become radians.
  void suffixed_number(uint32_t start, uint32_t digits) {
    std::string_view number = text_.substr(start, digits - start), suffix = text_.substr(digits, pos_ - digits);
    Diagnostic* d = sink_.report(DiagId::E0103, {start, at()}, "malformed number '" + std::string(number) +
                                                                  std::string(suffix) + "'");
    push(Tok::Number, start, at());
    if (!d) return;
    std::string fix;
    if (suffix == "f" || suffix == "F" || suffix == "u" || suffix == "lf" || suffix == "LF") {
      fix = std::string(number);
      d->help = "numbers have no type suffix (every number is a float): write " + fix;
    } else if (suffix == "deg" || suffix == "degrees" || suffix == "d") {
      fix = "(" + std::string(number) + " * PI / 180)";
      d->help = "angles are in radians: write " + fix;
    } else if (suffix == "rad") {
      fix = std::string(number);
      d->help = "angles are in radians already: write " + fix;
    }
    if (!fix.empty() && number.back() != '.') d->fixes.push_back({{start, at()}, fix});
  }

  // Scenes are evaluated in float and in double: a literal keeps its double
  // value, but its range is the float's. Past the largest float is E0104; a
  // non-zero literal below half the smallest float denormal (about 7e-46)
  // reads as 0, with a warning; denormals are kept.
  double literal_value(std::string_view s, Span span) {
    NumberRead<double> d = read_number<double>(s);
    NumberRead<float> f = read_number<float>(s);
    if (d.fault == NumberFault::NotANumber) {
      sink_.report(DiagId::E0103, span, "malformed number '" + std::string(s) + "'");
      return 0;
    }
    if (f.fault == NumberFault::BeyondRange) {
      sink_.report(DiagId::E0104, span, "number " + number_fault_text<float>(s, f.fault));
      return 0;
    }
    if (f.underflowed) {
      sink_.report(DiagId::W0003, span, "number " + underflow_text<float>(s) + " (write 0 for zero)");
      return 0;
    }
    return std::fabs(d.value) > FLT_MAX ? f.value : d.value;  // just above FLT_MAX, float rounds down to it
  }

  // A string: '"', then anything but '"', '\\', a line break or a control
  // character, then '"'. A bad string is still one String token, so the
  // parser reads on.
  void lex_string() {
    uint32_t start = at();
    ++pos_;
    while (pos_ < text_.size() && text_[pos_] != '"' && text_[pos_] != '\n') {
      auto u = static_cast<unsigned char>(text_[pos_]);
      if (text_[pos_] == '\\' || u < 0x20 || u == 0x7F) {
        const char* what = text_[pos_] == '\\' ? "a '\\': strings have no escapes (a path takes '/' on every system)"
                                               : "a control character: a string holds only printable text";
        sink_.report(DiagId::E0231, {at(), at() + 1}, std::string("bad string: ") + what);
      }
      pos_ += char_length(text_, pos_);
    }
    if (pos_ >= text_.size() || text_[pos_] != '"') {
      sink_.report(DiagId::E0230, {start, at()}, "unterminated string: add a closing '\"' on the same line");
      push(Tok::String, start, at());
      return;
    }
    ++pos_;
    push(Tok::String, start, at());
  }

  void lex_ident() {
    uint32_t start = at();
    while (pos_ < text_.size() && is_ident(text_[pos_])) ++pos_;
    if (too_long(start, "this name")) {
      push(Tok::Ident, start, at());
      return;
    }
    std::string_view s = text_.substr(start, pos_ - start);
    for (const Keyword& k : kKeywords)
      if (k.text == s) {
        if (starts_statement(k.tok)) statement_at_line_start();
        if (k.tok == Tok::KwThen || k.tok == Tok::KwElse) continue_line();
        push(k.tok, start, at());
        return;
      }
    push(Tok::Ident, start, at());
  }

  std::string_view text_;
  DiagSink& sink_;
  LexLimits limits_;
  size_t pos_ = 0;
  bool line_start_ = true;
  std::vector<Token> tokens_;
  std::vector<Tok> brackets_;
};

}  // namespace

std::vector<Token> lex(const Source& src, DiagSink& sink, LexLimits limits) {
  return Lexer(src.text(), sink, limits).run();
}

std::vector<Token> lex(std::string_view text, DiagSink& sink, LexLimits limits) {
  return Lexer(text, sink, limits).run();
}

std::string_view string_value(const Token& t) {
  std::string_view s = t.text;
  if (!s.empty() && s.front() == '"') s.remove_prefix(1);
  if (!s.empty() && s.back() == '"') s.remove_suffix(1);
  return s;
}

}  // namespace sdf
