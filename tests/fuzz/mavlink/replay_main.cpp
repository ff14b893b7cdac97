// A libFuzzer-compatible driver for compilers without -fsanitize=fuzzer (gcc): runs the harness
// over every file given (or every file in the directories given), then over the same inputs
// mutated (bit flips, truncations, splices) and over pure random data, with a fixed seed, so CI
// exercises the harness on every build. Prints how many inputs ran; exit status 0 unless the
// harness aborted.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

using Bytes = std::vector<uint8_t>;

void run(const Bytes& b) { LLVMFuzzerTestOneInput(b.data(), b.size()); }

Bytes read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Bytes> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::directory_iterator(p)) {
        if (e.is_regular_file()) corpus.push_back(read_file(e.path()));
      }
    } else {
      corpus.push_back(read_file(p));
    }
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR_OR_FILE...  (no inputs found)\n", argv[0]);
    return 2;
  }
  std::mt19937_64 rng(20261213);
  size_t runs = 0;
  for (const auto& c : corpus) {
    for (uint8_t chunk = 0; chunk < 64; ++chunk) {  // every chunking of the seed as it is
      Bytes b{chunk};
      b.insert(b.end(), c.begin(), c.end());
      run(b);
      ++runs;
    }
  }
  for (int i = 0; i < 200000; ++i) {
    Bytes b = corpus[rng() % corpus.size()];
    b.insert(b.begin(), static_cast<uint8_t>(rng()));
    switch (rng() % 4) {
      case 0:  // bit flips
        for (int k = 0, n = 1 + static_cast<int>(rng() % 8); k < n && !b.empty(); ++k) b[rng() % b.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
        break;
      case 1:  // truncation
        b.resize(rng() % (b.size() + 1));
        break;
      case 2: {  // splice with another seed
        const Bytes& o = corpus[rng() % corpus.size()];
        if (!o.empty()) b.insert(b.begin() + static_cast<std::ptrdiff_t>(rng() % (b.size() + 1)), o.begin() + static_cast<std::ptrdiff_t>(rng() % o.size()), o.end());
        break;
      }
      default: {  // random bytes
        Bytes r(rng() % 600);
        for (auto& x : r) x = static_cast<uint8_t>(rng());
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(rng() % (b.size() + 1)), r.begin(), r.end());
      }
    }
    run(b);
    ++runs;
  }
  std::printf("fuzz replay: %zu seed files, %zu inputs, no crash\n", corpus.size(), runs);
  return 0;
}
