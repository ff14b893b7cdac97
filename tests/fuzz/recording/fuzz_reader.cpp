// libFuzzer harness for the .uavlog reader (services/recorder: format.hpp): whatever the bytes,
// the reader either reads records or refuses with a FormatError naming the file (never another
// exception, a crash or a read past the file), and every record it returns passed its checks.
// The input is written to a file once per run (the Reader reads files, as uavloc-replay does).
#include <google/protobuf/stubs/logging.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "uavloc/recording/format.hpp"

namespace {

const std::string& scratch_path() {
  static const std::string path = [] {
    // Invalid UTF-8 in a string field is a parse failure the reader reports; protobuf would also
    // log it, once per input.
    google::protobuf::SetLogHandler([](google::protobuf::LogLevel, const char*, int, const std::string&) {});
    static char tmpl[] = "/tmp/uavloc-fuzz-recording-XXXXXX";  // outlives the atexit handler
    const int fd = mkstemp(tmpl);
    if (fd < 0) std::abort();
    close(fd);
    std::atexit([] { std::remove(tmpl); });
    return std::string(tmpl);
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uavloc::recording;
  const std::string& path = scratch_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    Reader r(path);
    Record rec;
    uint64_t n = 0;
    while (r.next(rec)) {
      ++n;
      if (rec.sample_case() == Record::SAMPLE_NOT_SET || topic_name(rec.sample_case()) != rec.topic()) std::abort();
      if (r.offset() > r.size()) std::abort();
    }
    if (n != r.records() || r.offset() > r.size()) std::abort();
    if (r.truncated() == r.warning().empty()) std::abort();  // a truncation always says where
  } catch (const FormatError& e) {
    if (std::string(e.what()).rfind(path, 0) != 0) std::abort();  // the message starts with the path
  }
  return 0;
}
