#include "tmlanguage.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <set>
#include <utility>

#include "blocks.h"
#include "builtins.h"
#include "checker.h"
#include "lexer.h"

namespace sdf {
namespace {

// ---- A JSON value, only as much as the grammar needs: objects keep their
// keys in the order given, so the output is the same on every run.
struct Json {
  enum class Kind { String, Array, Object } kind = Kind::String;
  std::string text;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> fields;

  Json(const char* s) : text(s) {}
  Json(std::string s) : text(std::move(s)) {}
  static Json array(std::vector<Json> v) { Json j(""); j.kind = Kind::Array; j.items = std::move(v); return j; }
  static Json object(std::vector<std::pair<std::string, Json>> f) {
    Json j("");
    j.kind = Kind::Object;
    j.fields = std::move(f);
    return j;
  }
};

void quote(std::string_view s, std::string& out) {
  out += '"';
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
      continue;
    }
    out += c;
  }
  out += '"';
}

void write(const Json& j, int indent, std::string& out) {
  std::string pad(static_cast<size_t>(indent) + 2, ' ');
  switch (j.kind) {
    case Json::Kind::String: quote(j.text, out); return;
    case Json::Kind::Array:
      out += "[\n";
      for (size_t i = 0; i < j.items.size(); ++i) {
        out += pad;
        write(j.items[i], indent + 2, out);
        out += i + 1 < j.items.size() ? ",\n" : "\n";
      }
      out += std::string(static_cast<size_t>(indent), ' ') + "]";
      return;
    case Json::Kind::Object:
      out += "{\n";
      for (size_t i = 0; i < j.fields.size(); ++i) {
        out += pad;
        quote(j.fields[i].first, out);
        out += ": ";
        write(j.fields[i].second, indent + 2, out);
        out += i + 1 < j.fields.size() ? ",\n" : "\n";
      }
      out += std::string(static_cast<size_t>(indent), ' ') + "}";
      return;
  }
}

// The same value as an XML property list, the form of .tmLanguage files
// that Sublime Text reads.
void xml_text(std::string_view s, std::string& out) {
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else out += c;
  }
}

void write_plist(const Json& j, int indent, std::string& out) {
  std::string pad(static_cast<size_t>(indent), ' ');
  switch (j.kind) {
    case Json::Kind::String:
      out += pad + "<string>";
      xml_text(j.text, out);
      out += "</string>\n";
      return;
    case Json::Kind::Array:
      out += pad + "<array>\n";
      for (const Json& item : j.items) write_plist(item, indent + 2, out);
      out += pad + "</array>\n";
      return;
    case Json::Kind::Object:
      out += pad + "<dict>\n";
      for (const auto& [key, value] : j.fields) {
        out += pad + "  <key>";
        xml_text(key, out);
        out += "</key>\n";
        write_plist(value, indent + 2, out);
      }
      out += pad + "</dict>\n";
      return;
  }
}

// ---- Regex pieces (Oniguruma syntax, as TextMate reads it).

std::string escape_regex(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (std::string_view("\\^$.|?*+()[]{}-/").find(c) != std::string_view::npos) out += '\\';
    out += c;
  }
  return out;
}

template <class Words>
std::string alternation(const Words& words) {
  std::vector<std::string> sorted(words.begin(), words.end());
  // longest first, so that "<=" is tried before "<"
  std::sort(sorted.begin(), sorted.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() > b.size() : a < b;
  });
  std::string out;
  for (const std::string& w : sorted) out += (out.empty() ? "" : "|") + escape_regex(w);
  return out;
}

constexpr const char* kIdent = "[A-Za-z_][A-Za-z0-9_]*";
// A name that is assigned or passed by name ("x = ...", "x: ..."): a
// contextual word or an input there is a name, not the word.
constexpr const char* kNotBound = "(?!\\s*(?:=(?!=)|:))";

Json scope(const std::string& name) { return Json::object({{"name", name}}); }
Json include(const std::string& rule) { return Json::object({{"include", rule}}); }
Json match(const std::string& regex, const std::string& name) {
  return Json::object({{"match", regex}, {"name", name}});
}
Json captures(std::vector<std::pair<std::string, Json>> groups) { return Json::object(std::move(groups)); }

// ---- The words.

// The scope of each keyword: what it does, for a theme's colours. A keyword
// missing here is still a keyword (keyword.other.sdf).
struct KeywordScope { std::string_view word; const char* scope; };
constexpr KeywordScope kKeywordScopes[] = {
    {"let", "storage.type.sdf"}, {"fix", "storage.type.sdf"}, {"param", "storage.type.sdf"},
    {"fn", "storage.type.function.sdf"}, {"import", "keyword.control.import.sdf"},
    {"if", "keyword.control.conditional.sdf"}, {"then", "keyword.control.conditional.sdf"},
    {"else", "keyword.control.conditional.sdf"}, {"for", "keyword.control.loop.sdf"},
    {"in", "keyword.control.loop.sdf"}, {"and", "keyword.operator.logical.sdf"},
    {"or", "keyword.operator.logical.sdf"}, {"not", "keyword.operator.logical.sdf"},
    {"scene", "keyword.other.scene.sdf"},
};

std::string keyword_scope(std::string_view word) {
  BlockKind kind;
  if (block_kind(word, kind)) return "keyword.other.block.sdf";
  for (const KeywordScope& k : kKeywordScopes)
    if (k.word == word) return k.scope;
  return "keyword.other.sdf";
}

// The scope of each operator of the grammar; one missing here is
// keyword.operator.sdf.
struct OperatorScope { std::string_view op; const char* scope; };
constexpr OperatorScope kOperatorScopes[] = {
    {"=", "keyword.operator.assignment.sdf"}, {"<", "keyword.operator.comparison.sdf"},
    {"<=", "keyword.operator.comparison.sdf"}, {">", "keyword.operator.comparison.sdf"},
    {">=", "keyword.operator.comparison.sdf"}, {"==", "keyword.operator.comparison.sdf"},
    {"!=", "keyword.operator.comparison.sdf"}, {"+", "keyword.operator.arithmetic.sdf"},
    {"-", "keyword.operator.arithmetic.sdf"}, {"*", "keyword.operator.arithmetic.sdf"},
    {"/", "keyword.operator.arithmetic.sdf"}, {"..", "keyword.operator.range.sdf"},
    {"->", "keyword.operator.arrow.sdf"}, {".", "punctuation.accessor.sdf"},
    {"(", "punctuation.parenthesis.begin.sdf"}, {")", "punctuation.parenthesis.end.sdf"},
    {"[", "punctuation.section.brackets.begin.sdf"}, {"]", "punctuation.section.brackets.end.sdf"},
    {"{", "punctuation.section.block.begin.sdf"}, {"}", "punctuation.section.block.end.sdf"},
    {",", "punctuation.separator.comma.sdf"}, {";", "punctuation.terminator.sdf"},
    {":", "punctuation.separator.key-value.sdf"},
};

std::string operator_scope(std::string_view op) {
  for (const OperatorScope& o : kOperatorScopes)
    if (o.op == op) return o.scope;
  return "keyword.operator.sdf";
}

std::vector<std::string> all_keywords(const GrammarWords& g) {
  std::vector<std::string> words = g.keywords;
  for (std::string_view w : keyword_texts())
    if (std::find(words.begin(), words.end(), w) == words.end()) words.emplace_back(w);
  return words;
}

// ---- The rules.

Json keyword_rules(const GrammarWords& g) {
  std::vector<std::string> scopes;
  std::vector<std::string> words = all_keywords(g);
  for (const std::string& w : words)
    if (std::find(scopes.begin(), scopes.end(), keyword_scope(w)) == scopes.end()) scopes.push_back(keyword_scope(w));
  std::sort(scopes.begin(), scopes.end());
  std::vector<Json> rules;
  for (const std::string& s : scopes) {
    std::vector<std::string> in_scope;
    for (const std::string& w : words)
      if (keyword_scope(w) == s) in_scope.push_back(w);
    rules.push_back(match("\\b(?:" + alternation(in_scope) + ")\\b", s));
  }
  if (!g.contextual.empty())
    rules.push_back(match("(?<!\\.)\\b(?:" + alternation(g.contextual) + ")\\b" + kNotBound, "keyword.control.sdf"));
  return Json::object({{"patterns", Json::array(std::move(rules))}});
}

// As the lexer reads numbers (compiler/lexer.cpp): digits with an optional
// '.' and digits (not the '.' of "0..6"), or '.' and digits, then an optional
// exponent; a number run into letters is malformed.
Json number_rules() {
  std::string body = "(?<!\\w)(?:[0-9]+(?:\\.(?!\\.)[0-9]*)?|\\.[0-9]+)";
  return Json::object({{"patterns", Json::array({
                                        match(body + "(?:[eE][+-]?[0-9]+)?(?!\\w)", "constant.numeric.sdf"),
                                        match(body + "(?:[eE][+-]?)?\\w+", "invalid.illegal.number.sdf"),
                                    })}});
}

Json comment_rules() {
  Json line = Json::object({{"match", "(//).*$"},
                            {"name", "comment.line.double-slash.sdf"},
                            {"captures", captures({{"1", scope("punctuation.definition.comment.sdf")}})}});
  Json block = Json::object({{"begin", "/\\*"},
                             {"end", "\\*/"},
                             {"name", "comment.block.sdf"},
                             {"captures", captures({{"0", scope("punctuation.definition.comment.sdf")}})}});
  return Json::object({{"patterns", Json::array({line, block})}});
}

// No escapes; a '\\' or a control character is an error, and a string ends
// at its line's end.
Json string_rule() {
  return Json::object({{"begin", "\""},
                       {"end", "\"|$"},
                       {"name", "string.quoted.double.sdf"},
                       {"beginCaptures", captures({{"0", scope("punctuation.definition.string.begin.sdf")}})},
                       {"endCaptures", captures({{"0", scope("punctuation.definition.string.end.sdf")}})},
                       {"patterns", Json::array({match("[\\\\\\x00-\\x08\\x0b-\\x1f\\x7f]", "invalid.illegal.string.sdf")})}});
}

// Built-ins where they are called; a name that is only spelled like one
// (a let named `length`) stays a name.
Json builtin_rule() {
  std::set<std::string> names;
  for (const BuiltinDecl& d : builtins()) names.insert(d.name);
  return match("\\b(?:" + alternation(names) + ")\\b(?=\\s*\\()", "support.function.sdf");
}

// The inputs: upper-case ones are constants (PI, TAU), the rest variables.
Json input_rules() {
  std::vector<std::string> constants, variables;
  for (std::string_view n : input_names())
    (std::all_of(n.begin(), n.end(), [](char c) { return c < 'a' || c > 'z'; }) ? constants : variables).emplace_back(n);
  std::vector<Json> rules;
  if (!constants.empty())
    rules.push_back(match("(?<!\\.)\\b(?:" + alternation(constants) + ")\\b" + kNotBound, "constant.language.sdf"));
  if (!variables.empty())
    rules.push_back(match("(?<!\\.)\\b(?:" + alternation(variables) + ")\\b" + kNotBound, "variable.language.sdf"));
  return Json::object({{"patterns", Json::array(std::move(rules))}});
}

Json declaration_rules() {
  auto named = [](const char* word, const char* word_scope, const char* name_scope) {
    return Json::object({{"match", std::string("\\b(") + word + ")\\s+(" + kIdent + ")"},
                         {"captures", captures({{"1", scope(word_scope)}, {"2", scope(name_scope)}})}});
  };
  return Json::object({{"patterns", Json::array({
                                        named("fn", "storage.type.function.sdf", "entity.name.function.sdf"),
                                        named("param", "storage.type.sdf", "variable.other.constant.sdf"),
                                        named("let|fix", "storage.type.sdf", "variable.other.definition.sdf"),
                                    })}});
}

// A settings block whose '{' is on its keyword's line: its entries (the
// table of compiler/blocks.h) are properties. Braces inside an entry's
// expression are a block expression, where the entries' names are names.
Json block_rule(BlockKind kind) {
  std::string head = std::string("\\b(") + block_name(kind) + ")";
  bool named = true;
  switch (kind) {
    case BlockKind::Camera: case BlockKind::Background: case BlockKind::Render: named = false; break;
    case BlockKind::Light: head += "(?:\\s+(" + std::string(kIdent) + "))?"; break;
    case BlockKind::Material: head += "\\s+(" + std::string(kIdent) + ")"; break;
  }
  std::vector<std::string> entries;
  for (std::string_view e : entry_names(kind)) entries.emplace_back(e);
  std::vector<Json> inside = {include("#comments"), include("#braces")};
  if (!entries.empty())
    inside.push_back(match("\\b(?:" + alternation(entries) + ")\\b(?=\\s*=(?!=))", "variable.other.property.sdf"));
  inside.push_back(include("$self"));
  return Json::object({{"begin", head + "\\s*(\\{)"},
                       {"end", "\\}"},
                       {"name", std::string("meta.block.") + block_name(kind) + ".sdf"},
                       {"beginCaptures", named ? captures({{"1", scope("keyword.other.block.sdf")},
                                                           {"2", scope("entity.name.section.sdf")},
                                                           {"3", scope("punctuation.section.block.begin.sdf")}})
                                               : captures({{"1", scope("keyword.other.block.sdf")},
                                                           {"2", scope("punctuation.section.block.begin.sdf")}})},
                       {"endCaptures", captures({{"0", scope("punctuation.section.block.end.sdf")}})},
                       {"patterns", Json::array(std::move(inside))}});
}

Json block_rules() {
  std::vector<Json> rules;
  for (BlockKind k : {BlockKind::Camera, BlockKind::Light, BlockKind::Material, BlockKind::Background, BlockKind::Render})
    rules.push_back(block_rule(k));
  return Json::object({{"patterns", Json::array(std::move(rules))}});
}

Json braces_rule() {
  return Json::object({{"begin", "\\{"},
                       {"end", "\\}"},
                       {"beginCaptures", captures({{"0", scope("punctuation.section.block.begin.sdf")}})},
                       {"endCaptures", captures({{"0", scope("punctuation.section.block.end.sdf")}})},
                       {"patterns", Json::array({include("$self")})}});
}

// One rule per scope, the scopes with longer operators first: at one place
// the first rule that matches wins, so "<=" must be tried before "=".
Json operator_rules(const GrammarWords& g) {
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;
  for (const std::string& op : g.operators) {
    std::string s = operator_scope(op);
    auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& gr) { return gr.first == s; });
    if (it == groups.end()) groups.push_back({s, {op}});
    else it->second.push_back(op);
  }
  auto longest = [](const std::vector<std::string>& ops) {
    size_t n = 0;
    for (const std::string& o : ops) n = std::max(n, o.size());
    return n;
  };
  std::sort(groups.begin(), groups.end(), [&](const auto& a, const auto& b) {
    return longest(a.second) != longest(b.second) ? longest(a.second) > longest(b.second) : a.first < b.first;
  });
  std::vector<Json> rules;
  for (const auto& [s, ops] : groups) rules.push_back(match(alternation(ops), s));
  return Json::object({{"patterns", Json::array(std::move(rules))}});
}

Json member_rule() {
  return Json::object({{"match", std::string("(\\.)(") + kIdent + ")"},
                       {"captures", captures({{"1", scope("punctuation.accessor.sdf")},
                                              {"2", scope("variable.other.member.sdf")}})}});
}

// The text between two markers of the ebnf, or empty.
std::string_view between(std::string_view text, std::string_view from, std::string_view to) {
  size_t a = text.find(from);
  if (a == std::string_view::npos) return {};
  a += from.size();
  size_t b = text.find(to, a);
  return text.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a);
}

bool is_word(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

// The ebnf without its comments.
std::string rules_text(std::string_view ebnf) {
  std::string out;
  for (size_t i = 0; i < ebnf.size();) {
    if (ebnf.compare(i, 2, "(*") == 0) {
      size_t end = ebnf.find("*)", i + 2);
      i = end == std::string_view::npos ? ebnf.size() : end + 2;
      continue;
    }
    out += ebnf[i++];
  }
  return out;
}

}  // namespace

GrammarWords grammar_words(std::string_view ebnf) {
  GrammarWords g;
  std::string_view line = between(between(ebnf, "(* ---- Tokens", "*)"), "keywords :", "NEWLINE");
  for (size_t i = 0; i < line.size();) {
    size_t j = i;
    while (j < line.size() && (std::isalnum(static_cast<unsigned char>(line[j])) || line[j] == '_')) ++j;
    if (j > i) g.keywords.emplace_back(line.substr(i, j - i));
    i = j + 1;
  }
  std::string rules = rules_text(ebnf);
  for (size_t i = rules.find('"'); i != std::string::npos; i = rules.find('"', i)) {
    size_t end = rules.find('"', i + 1);
    if (end == std::string::npos) break;
    std::string lit = rules.substr(i + 1, end - i - 1);
    i = end + 1;
    bool keyword = std::find(g.keywords.begin(), g.keywords.end(), lit) != g.keywords.end();
    std::vector<std::string>& into = is_word(lit) ? g.contextual : g.operators;
    if (!keyword && !lit.empty() && std::find(into.begin(), into.end(), lit) == into.end()) into.push_back(lit);
  }
  return g;
}

namespace {

Json grammar(std::string_view ebnf) {
  GrammarWords g = grammar_words(ebnf);
  // At one place the first rule that matches wins: declarations before the
  // keywords they start with, numbers before the '.' of a member, built-ins
  // and inputs before plain calls.
  std::vector<std::string> order = {"#comments", "#strings", "#blocks", "#declarations", "#keywords", "#numbers",
                                    "#builtins", "#inputs", "#calls", "#members", "#operators"};
  std::vector<Json> top;
  for (const std::string& r : order) top.push_back(include(r));
  Json calls = Json::object({{"match", std::string("\\b(") + kIdent + ")(?=\\s*\\()"},
                             {"captures", captures({{"1", scope("entity.name.function.call.sdf")}})}});
  return Json::object({
      {"comment", "Generated by sdfc_tmlanguage from grammar/sdf.ebnf, the lexer's keywords, the built-ins' table, "
                  "the checker's inputs and the settings blocks' entries. Do not edit: run `cmake --build build "
                  "--target editor-grammar`."},
      {"name", "sdf"},
      {"scopeName", "source.sdf"},
      {"fileTypes", Json::array({"sdf"})},
      {"patterns", Json::array(std::move(top))},
      {"repository", Json::object({{"comments", comment_rules()},
                                   {"strings", string_rule()},
                                   {"blocks", block_rules()},
                                   {"braces", braces_rule()},
                                   {"declarations", declaration_rules()},
                                   {"keywords", keyword_rules(g)},
                                   {"numbers", number_rules()},
                                   {"builtins", builtin_rule()},
                                   {"inputs", input_rules()},
                                   {"calls", calls},
                                   {"members", member_rule()},
                                   {"operators", operator_rules(g)}})},
  });
}

}  // namespace

std::string tmlanguage_json(std::string_view ebnf) {
  std::string out;
  write(grammar(ebnf), 0, out);
  return out + "\n";
}

std::string tmlanguage_plist(std::string_view ebnf) {
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!DOCTYPE plist PUBLIC \"-//Apple//DTD PLIST 1.0//EN\" \"http://www.apple.com/DTDs/PropertyList-1.0.dtd\">\n"
      "<plist version=\"1.0\">\n";
  write_plist(grammar(ebnf), 0, out);
  return out + "</plist>\n";
}

}  // namespace sdf
