// A libFuzzer-compatible main() for compilers without -fsanitize=fuzzer: runs the harness's
// LLVMFuzzerTestOneInput over every file of the directories (or files) given, then over a few
// thousand seeded random mutations of them, and fails if any input made it crash or abort.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    std::vector<std::filesystem::path> files;
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else {
      files.push_back(p);
    }
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      if (!in) {
        std::fprintf(stderr, "replay: cannot read %s\n", f.c_str());
        return 1;
      }
      inputs.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "replay: no inputs (usage: %s CORPUS_DIR|FILE...)\n", argv[0]);
    return 1;
  }
  for (const auto& s : inputs) {
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(s.data()), s.size());
  }
  // Cheap mutations: byte flips, cuts, splices of two seeds.
  std::mt19937 rng(12345);
  size_t runs = inputs.size();
  for (int k = 0; k < 5000; ++k) {
    std::string s = inputs[rng() % inputs.size()];
    switch (rng() % 3) {
      case 0:
        for (int f = 0; f < 4 && !s.empty(); ++f) s[rng() % s.size()] = static_cast<char>(rng());
        break;
      case 1:
        if (!s.empty()) s.resize(rng() % s.size());
        break;
      default: {
        const std::string& t = inputs[rng() % inputs.size()];
        s = s.substr(0, s.empty() ? 0 : rng() % s.size()) + t.substr(t.empty() ? 0 : rng() % t.size());
      }
    }
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(s.data()), s.size());
    ++runs;
  }
  std::printf("replay: %zu inputs from the corpus, %zu runs, no crash\n", inputs.size(), runs);
  return 0;
}
