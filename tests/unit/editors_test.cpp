// Editor support: the TextMate grammar (editors/sdf.tmLanguage.json, made by
// editors/tmlanguage.h) and `sdfc check --format json` (diagnostics.h).
//
// The grammar is read as an editor reads it: its regexes compiled by
// Oniguruma, TextMate's own engine, and lines tokenized by a small scanner
// with TextMate's rules (the earliest match wins, then the first rule; a
// begin/end rule's end is tried before its patterns). Its tokens are then
// compared with the lexer's over every example. The JSON diagnostics are
// parsed back with a small JSON reader and compared with the text ones.
#include <gtest/gtest.h>
#include <unistd.h>
// POSIX <regex.h> (which gtest includes) and Oniguruma both define struct
// re_registers: Oniguruma's is renamed here (its functions have C linkage,
// so the name of the struct their pointers point to does not matter).
#define re_registers onig_re_registers
#include <oniguruma.h>
#undef re_registers

#include <algorithm>
#include <map>
#include <memory>
#include <set>

#include "builtins.h"
#include "blocks.h"
#include "checker.h"
#include "lexer.h"
#include "test_util.h"
#include "tmlanguage.h"

namespace sdf::test {
namespace {

namespace fs = std::filesystem;

// ---- A JSON reader, strict enough to fail on what an editor would reject.

struct JValue {
  enum class Kind { Null, Bool, Number, String, Array, Object } kind = Kind::Null;
  bool boolean = false;
  double number = 0;
  std::string text;
  std::vector<JValue> items;
  std::vector<std::pair<std::string, JValue>> fields;

  const JValue* get(std::string_view key) const {
    for (const auto& [k, v] : fields)
      if (k == key) return &v;
    return nullptr;
  }
  const JValue& at(std::string_view key) const {
    static const JValue none;
    const JValue* v = get(key);
    return v ? *v : none;
  }
};

class JsonReader {
 public:
  explicit JsonReader(std::string_view text) : s_(text) {}
  // The one value the text holds; false (and why) on anything else.
  bool read(JValue& out, std::string& why) {
    bool ok = value(out, 0) && (space(), i_ == s_.size());
    if (!ok) why = "bad JSON at byte " + std::to_string(i_) + ": " + std::string(s_.substr(i_, 40));
    return ok;
  }

 private:
  void space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool literal(std::string_view word) {
    if (s_.substr(i_, word.size()) != word) return false;
    i_ += word.size();
    return true;
  }
  bool value(JValue& v, int depth) {
    space();
    if (depth > 64 || i_ >= s_.size()) return false;
    char c = s_[i_];
    if (c == '{') return object(v, depth);
    if (c == '[') return array(v, depth);
    if (c == '"') {
      v.kind = JValue::Kind::String;
      return string(v.text);
    }
    if (literal("null")) return true;
    for (bool b : {true, false})
      if (literal(b ? "true" : "false")) {
        v.kind = JValue::Kind::Bool;
        v.boolean = b;
        return true;
      }
    size_t start = i_;
    while (i_ < s_.size() && std::string_view("-+.eE0123456789").find(s_[i_]) != std::string_view::npos) ++i_;
    if (i_ == start) return false;
    v.kind = JValue::Kind::Number;
    v.number = std::stod(std::string(s_.substr(start, i_ - start)));
    return true;
  }
  bool object(JValue& v, int depth) {
    v.kind = JValue::Kind::Object;
    ++i_;
    space();
    if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
    while (true) {
      space();
      std::string key;
      JValue item;
      if (i_ >= s_.size() || s_[i_] != '"' || !string(key)) return false;
      space();
      if (i_ >= s_.size() || s_[i_++] != ':' || !value(item, depth + 1)) return false;
      v.fields.emplace_back(std::move(key), std::move(item));
      space();
      if (i_ < s_.size() && s_[i_] == ',') { ++i_; continue; }
      return i_ < s_.size() && s_[i_++] == '}';
    }
  }
  bool array(JValue& v, int depth) {
    v.kind = JValue::Kind::Array;
    ++i_;
    space();
    if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
    while (true) {
      JValue item;
      if (!value(item, depth + 1)) return false;
      v.items.push_back(std::move(item));
      space();
      if (i_ < s_.size() && s_[i_] == ',') { ++i_; continue; }
      return i_ < s_.size() && s_[i_++] == ']';
    }
  }
  static void utf8(uint32_t cp, std::string& out) {
    if (cp < 0x80) { out += static_cast<char>(cp); return; }
    if (cp < 0x800) { out += static_cast<char>(0xC0 | cp >> 6); }
    else if (cp < 0x10000) { out += static_cast<char>(0xE0 | cp >> 12); out += static_cast<char>(0x80 | (cp >> 6 & 0x3F)); }
    else { out += static_cast<char>(0xF0 | cp >> 18); out += static_cast<char>(0x80 | (cp >> 12 & 0x3F)); out += static_cast<char>(0x80 | (cp >> 6 & 0x3F)); }
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
  bool hex4(uint32_t& cp) {
    if (i_ + 4 > s_.size()) return false;
    cp = 0;
    for (int k = 0; k < 4; ++k) {
      char h = s_[i_++];
      int d = h >= '0' && h <= '9' ? h - '0' : h >= 'a' && h <= 'f' ? h - 'a' + 10 : h >= 'A' && h <= 'F' ? h - 'A' + 10 : -1;
      if (d < 0) return false;
      cp = cp * 16 + static_cast<uint32_t>(d);
    }
    return true;
  }
  // A string; control characters must be escaped, as JSON says.
  bool string(std::string& out) {
    ++i_;
    while (i_ < s_.size() && s_[i_] != '"') {
      auto u = static_cast<unsigned char>(s_[i_]);
      if (u < 0x20) return false;
      if (u != '\\') { out += s_[i_++]; continue; }
      if (++i_ >= s_.size()) return false;
      char e = s_[i_++];
      std::string_view from = "\"\\/bfnrt", to = "\"\\/\b\f\n\r\t";
      if (size_t k = from.find(e); k != std::string_view::npos) { out += to[k]; continue; }
      uint32_t cp = 0, low = 0;
      if (e != 'u' || !hex4(cp)) return false;
      if (cp >= 0xD800 && cp < 0xDC00) {
        if (!literal("\\u") || !hex4(low) || low < 0xDC00 || low >= 0xE000) return false;
        cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
      }
      utf8(cp, out);
    }
    return i_++ < s_.size();
  }

  std::string_view s_;
  size_t i_ = 0;
};

JValue parse_json(std::string_view text) {
  JValue v;
  std::string why;
  EXPECT_TRUE(JsonReader(text).read(v, why)) << why;
  return v;
}

// ---- Oniguruma.

struct Regex {
  OnigRegex reg = nullptr;
  std::string error;
  explicit Regex(const std::string& pattern) {
    static bool ready = [] {
      OnigEncoding enc = ONIG_ENCODING_UTF8;
      return onig_initialize(&enc, 1) == ONIG_NORMAL;
    }();
    EXPECT_TRUE(ready);
    OnigErrorInfo info;
    auto* p = reinterpret_cast<const OnigUChar*>(pattern.data());
    int r = onig_new(&reg, p, p + pattern.size(), ONIG_OPTION_CAPTURE_GROUP, ONIG_ENCODING_UTF8, ONIG_SYNTAX_DEFAULT, &info);
    if (r != ONIG_NORMAL) {
      OnigUChar buf[ONIG_MAX_ERROR_MESSAGE_LEN];
      onig_error_code_to_str(buf, r, &info);
      error = reinterpret_cast<char*>(buf);
      reg = nullptr;
    }
  }
  ~Regex() { if (reg) onig_free(reg); }
  Regex(const Regex&) = delete;
  Regex& operator=(const Regex&) = delete;

  // The first match at or after `from`: each group's [begin, end), -1 where
  // a group did not take part; empty when there is none.
  std::vector<std::pair<int, int>> search(std::string_view line, size_t from) const {
    std::vector<std::pair<int, int>> groups;
    if (!reg) return groups;
    OnigRegion* region = onig_region_new();
    auto* s = reinterpret_cast<const OnigUChar*>(line.data());
    int r = onig_search(reg, s, s + line.size(), s + from, s + line.size(), region, ONIG_OPTION_NONE);
    if (r >= 0)
      for (int g = 0; g < static_cast<int>(region->num_regs); ++g) groups.push_back({region->beg[g], region->end[g]});
    onig_region_free(region, 1);
    return groups;
  }
};

// ---- A TextMate scanner: match rules, begin/end rules, includes of the
// repository and of $self, names and captures.

class Scanner {
 public:
  explicit Scanner(const JValue& grammar) : g_(grammar) {}

  // Every regex of the grammar, compiled (for the test that they all do).
  void each_regex(const std::function<void(const std::string& where, const std::string& pattern)>& f) const {
    walk(g_, "grammar", f);
  }

  // Scopes per byte of each line (space-joined, outermost first), the state
  // carried from line to line as an editor carries it.
  std::vector<std::vector<std::string>> tokenize(std::string_view text) {
    std::vector<std::vector<std::string>> out;
    std::vector<Frame> stack;
    for (size_t start = 0; start <= text.size();) {
      size_t nl = text.find('\n', start);
      std::string line(text.substr(start, nl == std::string_view::npos ? std::string_view::npos : nl - start));
      line += '\n';
      out.push_back(tokenize_line(line, stack));
      if (nl == std::string_view::npos) break;
      start = nl + 1;
    }
    return out;
  }

 private:
  struct Frame {
    const JValue* rule;
    std::string scopes;  // with the rule's name
  };

  static void walk(const JValue& v, const std::string& where,
                   const std::function<void(const std::string&, const std::string&)>& f) {
    for (const auto& [k, item] : v.fields) {
      if ((k == "match" || k == "begin" || k == "end") && item.kind == JValue::Kind::String) f(where + "." + k, item.text);
      else walk(item, where + "." + k, f);
    }
    for (size_t i = 0; i < v.items.size(); ++i) walk(v.items[i], where + "[" + std::to_string(i) + "]", f);
  }

  const Regex& regex(const std::string& pattern) {
    auto& r = cache_[pattern];
    if (!r) r = std::make_unique<Regex>(pattern);
    return *r;
  }

  // The match and begin rules a list of patterns stands for, includes expanded.
  void flatten(const JValue& patterns, std::vector<const JValue*>& out, int depth = 0) {
    ASSERT_LT(depth, 16) << "includes nest too deep";
    for (const JValue& p : patterns.items) {
      if (const JValue* inc = p.get("include")) {
        if (inc->text == "$self") flatten(g_.at("patterns"), out, depth + 1);
        else if (const JValue* r = g_.at("repository").get(inc->text.substr(1))) {
          if (r->get("patterns") && !r->get("begin")) flatten(r->at("patterns"), out, depth + 1);
          else out.push_back(r);
        } else ADD_FAILURE() << "no repository rule " << inc->text;
      } else if (p.get("patterns") && !p.get("begin")) {
        flatten(p.at("patterns"), out, depth + 1);
      } else {
        out.push_back(&p);
      }
    }
  }

  static std::string with(const std::string& scopes, const JValue& name) {
    return name.kind == JValue::Kind::String ? scopes + " " + name.text : scopes;
  }
  static void paint(std::vector<std::string>& bytes, const std::vector<std::pair<int, int>>& m, const std::string& base,
                    const JValue& captures) {
    for (int i = m[0].first; i < m[0].second; ++i) bytes[i] = base;
    for (const auto& [k, c] : captures.fields) {
      size_t g = std::stoul(k);
      if (g >= m.size() || m[g].first < 0) continue;
      for (int i = m[g].first; i < m[g].second; ++i) bytes[i] = with(bytes[i], c.at("name"));
    }
  }

  std::vector<std::string> tokenize_line(const std::string& line, std::vector<Frame>& stack) {
    std::vector<std::string> bytes(line.size());
    size_t pos = 0, stuck = 0;
    while (pos < line.size()) {
      std::string scopes = stack.empty() ? "source.sdf" : stack.back().scopes;
      std::vector<const JValue*> rules;
      flatten(stack.empty() ? g_.at("patterns") : stack.back().rule->at("patterns"), rules);
      // the end first: it wins a tie
      std::vector<std::pair<int, int>> best;
      const JValue* winner = nullptr;
      if (!stack.empty()) best = regex(stack.back().rule->at("end").text).search(line, pos);
      for (const JValue* r : rules) {
        auto m = regex(r->get("match") ? r->at("match").text : r->at("begin").text).search(line, pos);
        if (!m.empty() && (best.empty() || m[0].first < best[0].first)) { best = m; winner = r; }
      }
      if (best.empty()) break;
      for (int i = static_cast<int>(pos); i < best[0].first; ++i) bytes[i] = scopes;
      if (!winner) {
        const JValue& rule = *stack.back().rule;
        paint(bytes, best, scopes, rule.get("endCaptures") ? rule.at("endCaptures") : rule.at("captures"));
        stack.pop_back();
      } else if (winner->get("match")) {
        paint(bytes, best, with(scopes, winner->at("name")), winner->at("captures"));
      } else {
        std::string inner = with(scopes, winner->at("name"));
        paint(bytes, best, inner, winner->get("beginCaptures") ? winner->at("beginCaptures") : winner->at("captures"));
        stack.push_back({winner, inner});
      }
      // an empty match moves nothing: after two, step one byte
      size_t next = static_cast<size_t>(best[0].second);
      stuck = next == pos ? stuck + 1 : 0;
      if (stuck > 1) { bytes[pos] = scopes; ++next; stuck = 0; }
      pos = next;
    }
    std::string rest = stack.empty() ? "source.sdf" : stack.back().scopes;
    for (; pos < line.size(); ++pos) bytes[pos] = rest;
    bytes.pop_back();  // the '\n' fed to the regexes
    return bytes;
  }

  const JValue& g_;
  std::map<std::string, std::unique_ptr<Regex>> cache_;
};

std::string ebnf() { return read_file(fs::path(source_dir()) / "grammar/sdf.ebnf"); }
const JValue& committed_grammar() {
  static const JValue g = parse_json(read_file(fs::path(source_dir()) / "editors/sdf.tmLanguage.json"));
  return g;
}

// The scopes of every byte of `word`'s first occurrence in a one-line text;
// the test fails when the word's bytes do not all have the same scopes (the
// grammar split it).
std::string scopes_at(const std::string& line, size_t at, size_t length) {
  Scanner s(committed_grammar());
  auto bytes = s.tokenize(line)[0];
  for (size_t i = at; i < at + length; ++i)
    EXPECT_EQ(bytes[i], bytes[at]) << "'" << line.substr(at, length) << "' is split in '" << line << "' at byte " << i;
  return bytes[at];
}
std::string scopes_of(const std::string& line, const std::string& word) {
  size_t at = line.find(word);
  if (at == std::string::npos) { ADD_FAILURE() << "'" << word << "' not in '" << line << "'"; return ""; }
  return scopes_at(line, at, word.size());
}

bool has(const std::string& scopes, std::string_view part) { return scopes.find(part) != std::string::npos; }

// ---- The grammar is the generator's output, and the generator reads the language.

TEST(EditorGrammar, CommittedFileIsTheGeneratorsOutput) {
  std::string committed = read_file(fs::path(source_dir()) / "editors/sdf.tmLanguage.json");
  EXPECT_TRUE(committed == tmlanguage_json(ebnf()))
      << "editors/sdf.tmLanguage.json is not what the language's tables give (a keyword, built-in, input or block "
         "entry was added or changed): regenerate it with `cmake --build build --target editor-grammar` and commit it";
}

// The property list (Sublime Text's form) is the same grammar: the
// generator's output, holding every regex of the JSON, XML-escaped.
TEST(EditorGrammar, PlistIsTheSameGrammar) {
  std::string plist = read_file(fs::path(source_dir()) / "editors/sdf.tmLanguage");
  EXPECT_TRUE(plist == tmlanguage_plist(ebnf()))
      << "editors/sdf.tmLanguage is stale: regenerate it with `cmake --build build --target editor-grammar`";
  Scanner s(committed_grammar());
  s.each_regex([&](const std::string& where, const std::string& pattern) {
    std::string xml;
    for (char c : pattern) xml += c == '<' ? std::string("&lt;") : c == '>' ? std::string("&gt;") : c == '&' ? std::string("&amp;") : std::string(1, c);
    EXPECT_NE(plist.find("<string>" + xml + "</string>"), std::string::npos) << where;
  });
  EXPECT_EQ(plist.find("<?xml"), 0u);
}

TEST(EditorGrammar, EbnfKeywordsAreTheLexers) {
  GrammarWords g = grammar_words(ebnf());
  std::set<std::string> ebnf_words(g.keywords.begin(), g.keywords.end()), lexer_words;
  for (std::string_view w : keyword_texts()) lexer_words.emplace(w);
  EXPECT_EQ(ebnf_words, lexer_words) << "grammar/sdf.ebnf's keyword line and the lexer's table differ";
  // the contextual words the rules quote, and the operators
  EXPECT_EQ(std::set<std::string>(g.contextual.begin(), g.contextual.end()),
            (std::set<std::string>{"iterate", "until", "while"}));
  for (const char* op : {"=", "..", "->", "<=", "!=", "(", "}", ",", ";", ":", "."})
    EXPECT_NE(std::find(g.operators.begin(), g.operators.end(), op), g.operators.end()) << op;
}

TEST(EditorGrammar, IsValidJsonWithItsNames) {
  const JValue& g = committed_grammar();
  EXPECT_EQ(g.at("scopeName").text, "source.sdf");
  ASSERT_EQ(g.at("fileTypes").items.size(), 1u);
  EXPECT_EQ(g.at("fileTypes").items[0].text, "sdf");
}

TEST(EditorGrammar, EveryRegexCompilesWithOniguruma) {
  Scanner s(committed_grammar());
  int n = 0;
  s.each_regex([&](const std::string& where, const std::string& pattern) {
    Regex r(pattern);
    EXPECT_TRUE(r.reg) << where << ": " << pattern << ": " << r.error;
    ++n;
  });
  EXPECT_GT(n, 20);
}

TEST(EditorGrammar, EveryKeywordAndOperatorOfTheEbnf) {
  GrammarWords g = grammar_words(ebnf());
  for (const std::string& w : g.keywords) {
    std::string s = scopes_of("x " + w + " y", w);
    EXPECT_TRUE(has(s, "keyword.") || has(s, "storage.type")) << w << ": " << s;
  }
  for (const std::string& op : g.operators) {
    std::string s = scopes_of("a " + op + " b", op);
    EXPECT_TRUE(has(s, "keyword.operator") || has(s, "punctuation.")) << op << ": " << s;
  }
  EXPECT_TRUE(has(scopes_of("let d = iterate (z = p) for i in 0..8 until z.x > 1 { z = z } -> z.x", "iterate"),
                  "keyword.control"));
  EXPECT_TRUE(has(scopes_of("iterate (z = p) for i in 0..8 until z.x > 1 { z = z } -> z.x", "until"), "keyword.control"));
  EXPECT_TRUE(has(scopes_of("iterate (z = p) for i in 0..8 while z.x > 1 { z = z } -> z.x", "while"), "keyword.control"));
  // names everywhere else
  EXPECT_FALSE(has(scopes_of("let until = 2", "until"), "keyword"));
  EXPECT_FALSE(has(scopes_of("f(while: 2)", "while"), "keyword"));
}

TEST(EditorGrammar, EveryBuiltinInputAndBlockEntry) {
  for (const BuiltinDecl& d : builtins())
    EXPECT_TRUE(has(scopes_of(std::string("let a = ") + d.name + "(1)", d.name), "support.function.sdf")) << d.name;
  for (std::string_view n : input_names()) {
    std::string s = scopes_at("let a = f(" + std::string(n) + ")", 10, n.size());
    EXPECT_TRUE(has(s, "variable.language") || has(s, "constant.language")) << n << ": " << s;
  }
  for (BlockKind k : {BlockKind::Camera, BlockKind::Light, BlockKind::Material, BlockKind::Background, BlockKind::Render})
    for (std::string_view e : entry_names(k)) {
      std::string name = k == BlockKind::Material || k == BlockKind::Light ? " m" : "";
      std::string line = std::string(block_name(k)) + name + " { " + std::string(e) + " = 1 }";
      std::string s = scopes_at(line, line.find("{ ") + 2, e.size());
      EXPECT_TRUE(has(s, "variable.other.property.sdf")) << line << ": " << s;
      EXPECT_TRUE(has(s, std::string("meta.block.") + block_name(k))) << line;
    }
}

TEST(EditorGrammar, NamesHoldingKeywordsAreNotSplit) {
  // every name but the leading keyword
  for (std::string line : {"let letter = format(iffy, orbit, notch, fnord, in_out, scene2, elsewhere, iterated)",
                           "fn lettuce(forward) = thence + android + importance + untilled + whiles"}) {
    Scanner s(committed_grammar());
    auto bytes = s.tokenize(line)[0];
    for (size_t i = line.find(' '); i < line.size(); ++i) {
      if (std::isalnum(static_cast<unsigned char>(line[i]))) {
        EXPECT_FALSE(has(bytes[i], "keyword") || has(bytes[i], "storage.type")) << line << " byte " << i << ": " << bytes[i];
      }
    }
  }
  EXPECT_TRUE(has(scopes_of("let letter = 1", "letter"), "variable.other.definition"));
  EXPECT_TRUE(has(scopes_of("let a = format(1)", "format"), "entity.name.function.call"));
  EXPECT_FALSE(has(scopes_of("let a = spheres(1)", "spheres"), "support.function"));
  EXPECT_FALSE(has(scopes_of("let length = 2", "length"), "support.function"));  // named, not called
}

TEST(EditorGrammar, NumbersAsTheLexerReadsThem) {
  for (const char* n : {"1", "0.5", ".5", "2.", "1e-3", "6.02E+23"})
    EXPECT_TRUE(has(scopes_of(std::string("let a = ") + n + " + b", n), "constant.numeric.sdf")) << n;
  std::string range = "for i in 0..6 { i }";
  EXPECT_TRUE(has(scopes_of(range, "0"), "constant.numeric"));
  EXPECT_TRUE(has(scopes_of(range, ".."), "keyword.operator.range"));
  EXPECT_TRUE(has(scopes_of(range, "6"), "constant.numeric"));
  EXPECT_TRUE(has(scopes_of("let a = 1abc", "1abc"), "invalid.illegal.number"));
  EXPECT_FALSE(has(scopes_of("let a = x1 + b2c", "1"), "constant.numeric"));
  EXPECT_TRUE(has(scopes_of("let a = p.xz", "xz"), "variable.other.member"));
}

TEST(EditorGrammar, CommentsAndStrings) {
  EXPECT_TRUE(has(scopes_of("let a = 1 // if let 2 \"x\"", "if let 2"), "comment.line.double-slash"));
  Scanner s(committed_grammar());
  auto lines = s.tokenize("let a = /* one\n if let 2\n*/ sphere(1)");
  EXPECT_TRUE(has(lines[1][1], "comment.block")) << lines[1][1];
  EXPECT_TRUE(has(lines[2][0], "comment.block"));
  EXPECT_TRUE(has(lines[2][3], "support.function")) << "the comment ends at */: " << lines[2][3];
  std::string imp = "import \"lib/if let.sdf\" // a library";
  EXPECT_TRUE(has(scopes_of(imp, "import"), "keyword.control.import"));
  EXPECT_TRUE(has(scopes_of(imp, "lib/if let.sdf"), "string.quoted.double"));
  EXPECT_TRUE(has(scopes_of(imp, "a library"), "comment.line"));
  // no escapes: a backslash is an error, and a string ends at its line's end
  EXPECT_TRUE(has(scopes_of("import \"a\\b\"", "\\"), "invalid.illegal"));
  auto open = Scanner(committed_grammar()).tokenize("import \"abc\nlet a = 1");
  EXPECT_TRUE(has(open[1][0], "storage.type")) << "an unterminated string ends with its line";
}

// Over every example and language test the lexer reads, the grammar's tokens are the lexer's: keywords (and
// only they, with the contextual words) in keyword scopes, numbers numeric,
// strings strings, and what lies between tokens white space or comment.
TEST(EditorGrammar, TokensOfEveryExampleAgreeWithTheLexer) {
  std::vector<fs::path> files;
  for (const char* dir : {"examples", "examples/lib", "tests/lang"})
    for (const fs::path& f : files_under(fs::path(source_dir()) / dir, ".sdf")) files.push_back(f);
  GrammarWords g = grammar_words(ebnf());
  int compared = 0;
  for (const fs::path& file : files) {
    std::string text = read_file(file);
    DiagSink sink;
    std::vector<Token> tokens = lex(std::string_view(text), sink);
    if (sink.has_errors()) continue;  // the lexer skipped what it could not read
    ++compared;
    Scanner s(committed_grammar());
    auto lines = s.tokenize(text);
    std::vector<std::string> bytes;
    for (const auto& l : lines) { bytes.insert(bytes.end(), l.begin(), l.end()); bytes.emplace_back("newline"); }
    std::vector<bool> in_token(text.size() + 1, false);
    for (const Token& t : tokens) {
      if (t.kind == Tok::Newline || t.kind == Tok::Eof) continue;
      std::string where = file.filename().string() + " at byte " + std::to_string(t.span.begin) + " '" + std::string(t.text) + "'";
      const std::string& sc = bytes[t.span.begin];
      for (uint32_t i = t.span.begin; i < t.span.end; ++i) in_token[i] = true;
      bool keyword = has(sc, "keyword.") && !has(sc, "keyword.operator.") ? true : has(sc, "storage.type");
      bool is_kw = std::string_view(tok_name(t.kind)).find_first_of("abcdefghijklmnopqrstuvwxyz") == 1;  // "'let'"
      bool contextual = std::find(g.contextual.begin(), g.contextual.end(), t.text) != g.contextual.end();
      bool ok = true;
      if (t.kind == Tok::Number) ok = has(sc, "constant.numeric");
      else if (t.kind == Tok::String) ok = has(sc, "string.quoted");
      else if (t.kind == Tok::Ident) ok = contextual || !keyword;
      else if (is_kw) ok = keyword || has(sc, "keyword.operator.logical");
      else ok = has(sc, "keyword.operator") || has(sc, "punctuation");
      EXPECT_TRUE(ok) << where << ": " << sc;
      for (uint32_t i = t.span.begin; i < t.span.end; ++i) {
        if (t.kind == Tok::Number || t.kind == Tok::Ident) {
          EXPECT_EQ(bytes[i], sc) << where << " split";
        }
        if (t.kind == Tok::String) {
          EXPECT_TRUE(has(bytes[i], "string.quoted")) << where;
        }
      }
    }
    for (size_t i = 0; i < text.size(); ++i) {
      if (!in_token[i] && !std::isspace(static_cast<unsigned char>(text[i]))) {
        EXPECT_TRUE(has(bytes[i], "comment")) << file.filename() << " byte " << i << " outside tokens: " << bytes[i];
      }
    }
  }
  EXPECT_GT(compared, 100);
}

// ---- sdfc check --format json.

class CheckJson : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("sdfc_editors_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string put(const std::string& rel, const std::string& text) const {
    write_file(dir_ / rel, text);
    return (dir_ / rel).string();
  }
  static std::string quoted(const std::string& path) {
    std::string q = "'";
    for (char c : path) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  }
  // The JSON lines of `sdfc check --format json`, each parsed.
  static std::vector<JValue> check_json(const std::string& path, int expect_rc) {
    std::string out, err;
    EXPECT_EQ(run_sdfc("check --format json " + quoted(path), &out, &err), expect_rc) << err;
    std::vector<JValue> lines;
    for (size_t a = 0; a < out.size();) {
      size_t nl = out.find('\n', a);
      EXPECT_NE(nl, std::string::npos) << "the output ends without a newline";
      if (nl == std::string::npos) break;
      lines.push_back(parse_json(std::string_view(out).substr(a, nl - a)));
      a = nl + 1;
    }
    return lines;
  }
  // "FILE:LINE:COL: severity[ID]" of each diagnostic of the text form, on stderr.
  static std::vector<std::string> text_heads(const std::string& path, int expect_rc) {
    std::string err;
    EXPECT_EQ(run_sdfc("check " + quoted(path), nullptr, &err), expect_rc);
    std::vector<std::string> heads;
    for (size_t a = 0; a < err.size();) {
      size_t nl = err.find('\n', a);
      std::string line = err.substr(a, nl - a);
      size_t b = line.find("]: ");
      bool diag = false;
      for (const char* sev : {": error[", ": warning[", ": note["}) diag = diag || line.find(sev) != std::string::npos;
      if (b != std::string::npos && diag)
        heads.push_back(line.substr(0, b + 1));
      if (nl == std::string::npos) break;
      a = nl + 1;
    }
    return heads;
  }
  // The text form shows the file's name as a terminal may (escape.h), JSON as it is.
  static std::string head(const JValue& d) {
    return terminal_text(d.at("file").text) + ":" + std::to_string(static_cast<int>(d.at("line").number)) + ":" +
           std::to_string(static_cast<int>(d.at("column").number)) + ": " + d.at("severity").text + "[" + d.at("id").text + "]";
  }
  // The JSON and the text form name the same diagnostics at the same places.
  std::vector<JValue> both(const std::string& path, int rc) const {
    std::vector<JValue> json = check_json(path, rc);
    std::vector<std::string> heads;
    for (const JValue& d : json) heads.push_back(head(d));
    EXPECT_EQ(heads, text_heads(path, rc));
    return json;
  }

  fs::path dir_;
};

TEST_F(CheckJson, ErrorWithDidYouMeanAndExitStatus) {
  std::string path = put("bad.sdf", "let r = 1\nscene = spehre(r)\n");
  std::vector<JValue> d = both(path, 1);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].at("severity").text, "error");
  EXPECT_EQ(d[0].at("id").text, "E0302");
  EXPECT_NE(d[0].at("message").text.find("did you mean 'sphere'"), std::string::npos) << d[0].at("message").text;
  EXPECT_EQ(d[0].at("line").number, 2);
  EXPECT_EQ(d[0].at("column").number, 9);
  EXPECT_EQ(d[0].at("end_line").number, 2);
  EXPECT_EQ(d[0].at("end_column").number, 15);  // exclusive: 'spehre' is columns 9 to 14
  EXPECT_EQ(d[0].at("offset").number, 18);
  EXPECT_EQ(d[0].at("end_offset").number, 24);
  EXPECT_EQ(d[0].at("file").text, path);
  EXPECT_EQ(d[0].at("notes").kind, JValue::Kind::Array);
  EXPECT_EQ(d[0].at("fixes").kind, JValue::Kind::Array);
  // clean: exit 0 and no output at all
  EXPECT_TRUE(check_json(put("good.sdf", "scene = sphere(1)\n"), 0).empty());
  std::string err;
  EXPECT_EQ(run_sdfc("check --format yaml " + quoted(path), nullptr, &err), 2);
  EXPECT_EQ(run_sdfc("check --format json " + quoted((dir_ / "missing.sdf").string()), nullptr, &err), 1);
}

TEST_F(CheckJson, WarningsExitZeroNotesAndFixIts) {
  std::vector<JValue> w = both(put("warn.sdf", "scene = sphere(1 + 1e-50)\n"), 0);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].at("severity").text, "warning");
  EXPECT_EQ(w[0].at("id").text, "W0003");

  std::vector<JValue> n = both(put("twice.sdf", "let a = 1\nlet a = 2\nscene = sphere(a)\n"), 1);
  ASSERT_GE(n.size(), 1u);
  const JValue& notes = n[0].at("notes");
  ASSERT_EQ(notes.items.size(), 1u);
  EXPECT_NE(notes.items[0].at("message").text.find("first definition"), std::string::npos);
  EXPECT_EQ(notes.items[0].at("line").number, 1);
  EXPECT_EQ(notes.items[0].at("column").number, 5);

  std::string fix_path = put("ops.sdf", "let a = 1\nscene = if a > 0 && a < 2 then sphere(1) else box(vec3(1))\n");
  std::vector<JValue> f = both(fix_path, 1);
  ASSERT_GE(f.size(), 1u);
  EXPECT_EQ(f[0].at("id").text, "E0101");
  EXPECT_EQ(f[0].at("help").text, "write 'and'");
  ASSERT_EQ(f[0].at("fixes").items.size(), 1u);
  const JValue& fix = f[0].at("fixes").items[0];
  EXPECT_EQ(fix.at("text").text, "and");
  EXPECT_EQ(fix.at("line").number, 2);
  EXPECT_EQ(fix.at("column").number, 18);
  EXPECT_EQ(fix.at("end_column").number, 20);
  // the fix-it, applied at its byte offsets, gives a scene that checks
  std::string text = read_file(fix_path);
  auto b = static_cast<size_t>(fix.at("offset").number), e = static_cast<size_t>(fix.at("end_offset").number);
  text.replace(b, e - b, fix.at("text").text);
  EXPECT_TRUE(check_json(put("fixed.sdf", text), 0).empty()) << text;
  // a diagnostic without a help line has null there
  EXPECT_EQ(w[0].at("help").kind, JValue::Kind::Null);
}

// Past the sink's 50 warnings the rest are counted: on stderr, so that
// stdout stays JSON lines only.
TEST_F(CheckJson, DroppedWarningsAreCountedOnStderr) {
  std::string text, sum = "1";
  for (int i = 0; i < DiagSink::max_warnings + 10; ++i) {
    text += "let a" + std::to_string(i) + " = 1e-50\n";
    sum += " + a" + std::to_string(i);
  }
  std::string path = put("many.sdf", text + "scene = sphere(" + sum + ")\n"), out, err;
  EXPECT_EQ(run_sdfc("check --format json " + quoted(path), &out, &err), 0);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), DiagSink::max_warnings);
  EXPECT_NE(err.find("10 more warnings not listed"), std::string::npos) << err;
  EXPECT_EQ(check_json(path, 0).size(), static_cast<size_t>(DiagSink::max_warnings));
}

TEST_F(CheckJson, ImportedFilesNameTheirFile) {
  std::string lib = put("lib.sdf", "fn leg(h) = box(vec3(0.05, h, 0.05))\nlet oops = )\n");
  std::string main = put("main.sdf", "import \"lib.sdf\"\nscene = leg(0.5)\n");
  std::vector<JValue> d = both(main, 1);
  ASSERT_GE(d.size(), 1u);
  EXPECT_EQ(d[0].at("file").text, lib);
  EXPECT_EQ(d[0].at("line").number, 2);
  EXPECT_EQ(d[0].at("column").number, 12);
  const JValue& notes = d[0].at("notes");
  ASSERT_GE(notes.items.size(), 1u);
  EXPECT_EQ(notes.items[0].at("message").text, lib + " is imported here");
  EXPECT_EQ(notes.items[0].at("file").text, main);
  EXPECT_EQ(notes.items[0].at("line").number, 1);
  EXPECT_EQ(notes.items[0].at("column").number, 8);  // the path, as the text form says
  // an import that is not found is the importing file's
  std::vector<JValue> m = both(put("lost.sdf", "import \"nowhere.sdf\"\nscene = sphere(1)\n"), 1);
  ASSERT_GE(m.size(), 1u);
  EXPECT_EQ(m[0].at("file").text, (dir_ / "lost.sdf").string());
}

// Quotes, backslashes and a tab in a file's name and a message, non-ASCII
// text before the span: escaped on the way out, the same on the way back;
// columns count characters, offsets bytes.
TEST_F(CheckJson, EscapesAndColumnUnits) {
  std::string odd = put("we\"ird\tname.sdf", "/* \xC3\xA9t\xC3\xA9 */ scene = spehre(1)\n");
  std::vector<JValue> d = both(odd, 1);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].at("file").text, odd);
  EXPECT_EQ(d[0].at("column").number, 19);  // "/* été */ scene = " is 18 characters
  EXPECT_EQ(d[0].at("offset").number, 20);  // and 20 bytes
  std::vector<JValue> s = both(put("str.sdf", "import \"a\\b.sdf\n"), 1);
  ASSERT_GE(s.size(), 2u);
  std::set<std::string> messages;
  for (const JValue& j : s) messages.insert(j.at("message").text);
  EXPECT_TRUE(messages.count("unterminated string: add a closing '\"' on the same line")) << *messages.begin();
  EXPECT_TRUE(messages.count("bad string: a '\\': strings have no escapes (a path takes '/' on every system)"));

  EXPECT_EQ(json_string("a\"b\\c\td\ne\x01\x7f\xC3\xA9\xE2\x88\x92\xFF"),
            "\"a\\\"b\\\\c\\td\\ne\\u0001\\u007f\xC3\xA9\xE2\x88\x92\\ufffd\"");
  JValue back = parse_json(json_string("tab\there \"q\" \\ \x02 \xF0\x9F\x99\x82"));
  EXPECT_EQ(back.text, "tab\there \"q\" \\ \x02 \xF0\x9F\x99\x82");
}

// The JSON carries what the text form does, diagnostic by diagnostic, for
// every scene of the language suite that has errors or warnings.
TEST_F(CheckJson, AgreesWithTheDiagnosticsAsData) {
  int compared = 0;
  for (const fs::path& file : files_under(fs::path(source_dir()) / "tests/lang", ".sdf")) {
    Compilation c = compile(file.string(), read_file(file));
    if (c.diags.all().empty()) continue;
    std::string json = render_all_json(*c.source, c.diags);
    size_t a = 0;
    for (const Diagnostic& d : c.diags.all()) {
      size_t nl = json.find('\n', a);
      ASSERT_NE(nl, std::string::npos);
      JValue j = parse_json(std::string_view(json).substr(a, nl - a));
      a = nl + 1;
      LineCol lc = c.source->line_col(d.span.begin);
      EXPECT_EQ(j.at("id").text, diag_info(d.id).code) << file;
      EXPECT_EQ(j.at("message").text, d.message) << file;
      EXPECT_EQ(j.at("line").number, lc.line) << file;
      EXPECT_EQ(j.at("column").number, lc.col) << file;
      EXPECT_EQ(j.at("fixes").items.size(), d.fixes.size()) << file;
      EXPECT_EQ(j.at("help").kind == JValue::Kind::Null, d.help.empty()) << file;
      ++compared;
    }
    EXPECT_EQ(a, json.size()) << file;
  }
  EXPECT_GT(compared, 50);
}

}  // namespace
}  // namespace sdf::test
