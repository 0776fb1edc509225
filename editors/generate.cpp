// sdfc_tmlanguage GRAMMAR.ebnf: prints editors/sdf.tmLanguage.json (see
// compiler/tmlanguage.h). Run through `cmake --build build --target
// editor-grammar`, which writes the committed file.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "tmlanguage.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: sdfc_tmlanguage grammar/sdf.ebnf > editors/sdf.tmLanguage.json\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "sdfc_tmlanguage: cannot read '%s'\n", argv[1]);
    return 1;
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::string json = sdf::tmlanguage_json(text.str());
  return std::fwrite(json.data(), 1, json.size(), stdout) == json.size() ? 0 : 1;
}
