// The editor grammar: the language's words -> a TextMate grammar.
//
// Takes grammar/sdf.ebnf's text and reads the rest from the tables the
// compiler itself uses: the lexer's keywords, the built-ins' table, the
// checker's input names and the settings blocks' entries. Gives
// editors/sdf.tmLanguage.json (scopeName source.sdf), the grammar VS Code,
// Sublime Text and GitHub's highlighter read, as deterministic JSON text,
// and editors/sdf.tmLanguage, the same as a property list.
// The committed files are these functions' output: a test compares the two, so
// a new keyword, built-in or block entry cannot reach a release without the
// grammar knowing it (regenerate with `cmake --build build --target
// editor-grammar`).
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace sdf {

// The words and operators of grammar/sdf.ebnf.
struct GrammarWords {
  // The "keywords :" line of the tokens section, in its order.
  std::vector<std::string> keywords;
  // Words quoted in the rules that are not on the keywords line ("iterate",
  // "until", "while"): words only where the rule puts them, names elsewhere.
  std::vector<std::string> contextual;
  // Every quoted literal of the rules that is not a word ("=", "..", "->").
  std::vector<std::string> operators;
};
// Comments ("(* ... *)") are skipped, except the tokens section's keyword line.
GrammarWords grammar_words(std::string_view ebnf);

// The grammar as JSON, two-space indented, ending in a newline. Keywords are
// the lexer's (compiler/lexer.h) and the ebnf's keyword line together.
std::string tmlanguage_json(std::string_view ebnf);
// The same grammar as an XML property list (editors/sdf.tmLanguage), the
// form Sublime Text and TextMate itself load.
std::string tmlanguage_plist(std::string_view ebnf);

}  // namespace sdf
