// sdfc_fuzz_dict: prints tests/fuzz/sdf.dict (see dictionary.h). Run through
// `cmake --build build --target fuzz-dict`, which writes the committed file.
#include <cstdio>

#include "dictionary.h"

int main() {
  std::string dict = sdf::fuzz_dictionary();
  return std::fwrite(dict.data(), 1, dict.size(), stdout) == dict.size() ? 0 : 1;
}
