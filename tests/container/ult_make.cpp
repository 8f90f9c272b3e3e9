// ult_make: writes a synthetic .ult for the command-line tests (the codec
// does not exist yet, so payloads are deterministic bytes).
//   ult_make OUT [--segments N] [--frames F] [--payload BYTES] [--first-number K] [--open]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "ult_test_util.h"

int main(int argc, char** argv) {
  using namespace ultron;
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: ult_make OUT [--segments N] [--frames F] [--payload BYTES] [--first-number K] [--open]\n");
    return 2;
  }
  test::FileSpec spec;
  spec.segments = 5;
  spec.frames = {30};
  spec.payload = {1000};
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> uint64_t {
      if (i + 1 >= argc) std::exit(2);
      return std::strtoull(argv[++i], nullptr, 10);
    };
    if (a == "--segments")
      spec.segments = value();
    else if (a == "--frames")
      spec.frames = {static_cast<uint32_t>(value())};
    else if (a == "--payload")
      spec.payload = {static_cast<size_t>(value())};
    else if (a == "--first-number")
      spec.first_number = value();
    else if (a == "--open")
      spec.close = false;
    else {
      std::fprintf(stderr, "ult_make: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  test::write_file(argv[1], test::make_file(spec).bytes);
  return 0;
}
