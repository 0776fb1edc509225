// sdfc_tmlanguage [--plist] GRAMMAR.ebnf: prints editors/sdf.tmLanguage.json,
// or with --plist editors/sdf.tmLanguage (see editors/tmlanguage.h). Run
// through `cmake --build build --target editor-grammar`, which writes the
// committed files.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "tmlanguage.h"

int main(int argc, char** argv) {
  bool plist = argc == 3 && std::string(argv[1]) == "--plist";
  if (argc != 2 && !plist) {
    std::fprintf(stderr, "usage: sdfc_tmlanguage [--plist] grammar/sdf.ebnf > editors/sdf.tmLanguage.json\n");
    return 2;
  }
  const char* path = argv[argc - 1];
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "sdfc_tmlanguage: cannot read '%s'\n", path);
    return 1;
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::string json = plist ? sdf::tmlanguage_plist(text.str()) : sdf::tmlanguage_json(text.str());
  return std::fwrite(json.data(), 1, json.size(), stdout) == json.size() ? 0 : 1;
}
