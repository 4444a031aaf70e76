// Prints the Poisson disks of glsl/common/shadow.glsl (kBlockerSearchSamples[32],
// kPCFSamples[49]) from their fixed seeds, or writes them into a file between its marker lines:
//
//   build/tools/generators/gen_poisson                                   print the GLSL
//   build/tools/generators/gen_poisson --write glsl/common/shadow.glsl   replace the text between the markers
//
// The generator itself is reference/common/shadow.h (poisson_disk, poisson_glsl), shared with the
// test that checks the committed arrays against it.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "reference/common/shadow.h"

int main(int argc, char** argv) {
  using namespace sc::ref;
  try {
    const std::string text = poisson_glsl();
    if (argc == 1) {
      std::cout << kPoissonBegin << "\n" << text << kPoissonEnd << "\n";
      return 0;
    }
    if (argc != 3 || std::strcmp(argv[1], "--write") != 0) {
      std::cerr << "usage: gen_poisson [--write FILE]\n";
      return 2;
    }
    std::ifstream in(argv[2]);
    if (!in) {
      std::cerr << "gen_poisson: cannot read " << argv[2] << "\n";
      return 2;
    }
    std::stringstream s;
    s << in.rdbuf();
    std::string file = s.str();
    const auto b = file.find(std::string(kPoissonBegin) + "\n");
    const auto e = file.find(kPoissonEnd, b == std::string::npos ? 0 : b);
    if (b == std::string::npos || e == std::string::npos) {
      std::cerr << "gen_poisson: " << argv[2] << " lacks the marker lines\n  " << kPoissonBegin << "\n  "
                << kPoissonEnd << "\n";
      return 2;
    }
    const auto start = b + std::strlen(kPoissonBegin) + 1;
    file.replace(start, e - start, text);
    std::ofstream(argv[2], std::ios::trunc) << file;
    return 0;
  } catch (const std::exception& ex) {
    std::cerr << "gen_poisson: " << ex.what() << "\n";
    return 1;
  }
}
