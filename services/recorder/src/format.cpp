#include "uavloc/recording/format.hpp"

#include <fcntl.h>
#include <google/protobuf/io/coded_stream.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

namespace uavloc::recording {

namespace {

struct TopicName {
  Record::SampleCase c;
  std::string_view name;
};

constexpr TopicName kTopics[] = {
    {Record::kDronePose, "DronePose"},         {Record::kRangeSample, "RangeSample"},
    {Record::kGroundTruth, "GroundTruth"},     {Record::kDroneTruth, "DroneTruth"},
    {Record::kMissionState, "MissionState"},   {Record::kPositionEstimate, "PositionEstimate"},
    {Record::kServiceHealth, "ServiceHealth"},
};

// The CRC-32C table (reflected polynomial 0x82F63B78), built once.
struct Crc32cTable {
  uint32_t t[256];
  Crc32cTable() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ ((c & 1) ? 0x82F63B78u : 0u);
      t[i] = c;
    }
  }
};

void append_le32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

uint32_t le32(const char* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(p[i]);
  return v;
}

void append_varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7F) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

}  // namespace

uint32_t crc32c(std::string_view bytes, uint32_t crc) {
  static const Crc32cTable table;
  crc = ~crc;
  for (const char ch : bytes) crc = table.t[(crc ^ static_cast<uint8_t>(ch)) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

std::string_view topic_name(Record::SampleCase c) {
  for (const auto& t : kTopics)
    if (t.c == c) return t.name;
  return {};
}

Record::SampleCase sample_case(std::string_view topic) {
  for (const auto& t : kTopics)
    if (t.name == topic) return t.c;
  return Record::SAMPLE_NOT_SET;
}

const std::vector<std::string>& all_topics() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& t : kTopics) v.emplace_back(t.name);
    return v;
  }();
  return names;
}

// --- Writer -----------------------------------------------------------------------------------

Writer::Writer(const std::string& path, Header header, bool overwrite) : path_(path) {
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (overwrite ? O_TRUNC : O_EXCL);
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) {
    if (errno == EEXIST)
      throw std::system_error(errno, std::generic_category(),
                              path + ": exists (choose another name or pass --overwrite)");
    fail("cannot create");
  }
  f_ = ::fdopen(fd, "wb");
  if (!f_) {
    ::close(fd);
    fail("fdopen");
  }
  header.set_format_version(kFormatVersion);
  buf_.append(kMagic);
  put(header);
  flush();
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
  }
}

void Writer::fail(const char* what) const {
  throw std::system_error(errno, std::generic_category(), path_ + ": " + what);
}

void Writer::put(const google::protobuf::MessageLite& m) {
  const size_t n = m.ByteSizeLong();
  append_varint(buf_, n);
  const size_t at = buf_.size();
  buf_.resize(at + n);
  if (!m.SerializeToArray(buf_.data() + at, static_cast<int>(n)))
    throw std::runtime_error(path_ + ": cannot serialize a " + m.GetTypeName());
  append_le32(buf_, crc32c(std::string_view(buf_).substr(at, n)));
}

void Writer::write(const Record& r) {
  if (!f_) throw std::logic_error(path_ + ": write after close");
  put(r);
  ++records_;
  if (buf_.size() >= (1u << 16)) flush();
}

void Writer::flush() {
  if (!f_) return;
  if (!buf_.empty()) {
    if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size()) fail("write failed");
    bytes_ += buf_.size();
    buf_.clear();
  }
  if (std::fflush(f_) != 0) fail("write failed");
}

void Writer::close() {
  if (!f_) return;
  flush();
  const int sync_rc = ::fsync(::fileno(f_));
  const int close_rc = std::fclose(f_);
  f_ = nullptr;
  if (sync_rc != 0 && errno != EINVAL) fail("fsync failed");  // EINVAL: e.g. a pipe
  if (close_rc != 0) fail("close failed");
}

// --- Reader -----------------------------------------------------------------------------------

Reader::Reader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw FormatError(path + ": cannot open: " + std::generic_category().message(errno));
  in_.seekg(0, std::ios::end);
  size_ = static_cast<uint64_t>(in_.tellg());
  in_.seekg(0);
  if (size_ == 0) throw FormatError(path + ": not a uavloc recording (empty file)");
  char magic[kMagic.size()] = {};
  in_.read(magic, sizeof magic);
  const auto got = static_cast<size_t>(in_.gcount());
  if (std::string_view(magic, got) != kMagic.substr(0, got) || got < kMagic.size()) {
    if (std::string_view(magic, got) == kMagic.substr(0, got))
      throw FormatError(path + ": not a uavloc recording (cut short inside the magic bytes)");
    throw FormatError(path + ": not a uavloc recording (bad magic: expected \\x89UAVLOG\\n)");
  }
  offset_ = kMagic.size();
  uint64_t n = 0, nb = 0;
  if (read_varint(n, nb) != Varint::kOk || n > kMaxHeaderBytes)
    throw FormatError(path + ": not a uavloc recording (bad header length at byte 8)");
  body_.resize(n);
  in_.read(body_.data(), static_cast<std::streamsize>(n));
  if (static_cast<uint64_t>(in_.gcount()) != n)
    throw FormatError(path + ": cut short inside the header (" + std::to_string(size_) +
                      " bytes; the recorder stopped before writing it)");
  if (!header_.ParseFromString(body_))
    throw FormatError(path + ": not a uavloc recording (the header at byte 8 does not parse)");
  if (header_.format_version() < kOldestFormatVersion || header_.format_version() > kFormatVersion)
    throw FormatError(path + ": format version " + std::to_string(header_.format_version()) +
                      " is not supported (this build reads versions " + std::to_string(kOldestFormatVersion) +
                      " to " + std::to_string(kFormatVersion) + ")");
  offset_ += nb + n;
  if (checksummed()) {
    char crc[4];
    in_.read(crc, sizeof crc);
    if (in_.gcount() != sizeof crc)
      throw FormatError(path + ": cut short inside the header's checksum (" + std::to_string(size_) + " bytes)");
    if (le32(crc) != crc32c(body_))
      throw FormatError(path + ": the header's checksum does not match its bytes (the file is damaged)");
    offset_ += sizeof crc;
  }
}

Reader::Varint Reader::read_varint(uint64_t& v, uint64_t& nbytes) {
  v = 0;
  nbytes = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    const int c = in_.get();
    if (c == std::char_traits<char>::eof()) return Varint::kEof;
    ++nbytes;
    v |= static_cast<uint64_t>(c & 0x7F) << shift;
    if (!(c & 0x80)) return Varint::kOk;
  }
  return Varint::kTooLong;
}

void Reader::corrupt(uint64_t at, const std::string& why) const {
  throw FormatError(path_ + ": corrupt record at byte " + std::to_string(at) + ": " + why + " (" +
                    std::to_string(records_) + " good records before it)");
}

bool Reader::next(Record& out) {
  if (done_) return false;
  const uint64_t at = offset_;
  uint64_t n = 0, nb = 0;
  switch (read_varint(n, nb)) {
    case Varint::kOk:
      break;
    case Varint::kEof:
      done_ = true;
      if (nb == 0) return false;  // the clean end
      truncated_ = true;
      warning_ = path_ + ": cut short at byte " + std::to_string(at) +
                 " inside a record's length; read " + std::to_string(records_) +
                 " complete records (was the recorder killed?)";
      return false;
    case Varint::kTooLong:
      corrupt(at, "over-long length varint");
  }
  if (n > kMaxRecordBytes)
    corrupt(at, "length " + std::to_string(n) + " exceeds the maximum record size of " +
                    std::to_string(kMaxRecordBytes) + " bytes");
  body_.resize(n);
  in_.read(body_.data(), static_cast<std::streamsize>(n));
  const auto got = static_cast<uint64_t>(in_.gcount());
  if (got != n) {
    done_ = true;
    truncated_ = true;
    warning_ = path_ + ": cut short at byte " + std::to_string(at) + ": the last record has " +
               std::to_string(got) + " of its " + std::to_string(n) + " bytes; read " +
               std::to_string(records_) + " complete records (was the recorder killed?)";
    return false;
  }
  uint64_t crc_bytes = 0;
  if (checksummed()) {
    char crc[4];
    in_.read(crc, sizeof crc);
    crc_bytes = static_cast<uint64_t>(in_.gcount());
    if (crc_bytes != sizeof crc) {
      done_ = true;
      truncated_ = true;
      warning_ = path_ + ": cut short at byte " + std::to_string(at) + ": the last record's checksum has " +
                 std::to_string(crc_bytes) + " of its 4 bytes; read " + std::to_string(records_) +
                 " complete records (was the recorder killed?)";
      return false;
    }
    const uint32_t want = le32(crc), got_crc = crc32c(body_);
    if (want != got_crc) {
      char why[96];
      std::snprintf(why, sizeof why, "checksum mismatch (CRC-32C %08x stored, %08x computed over its %llu bytes)",
                    want, got_crc, static_cast<unsigned long long>(n));
      corrupt(at, why);
    }
  }
  out.Clear();
  if (!out.ParseFromString(body_)) corrupt(at, "the " + std::to_string(n) + " bytes do not parse");
  if (out.sample_case() == Record::SAMPLE_NOT_SET) corrupt(at, "no sample in the record");
  if (topic_name(out.sample_case()) != out.topic())
    corrupt(at, "topic '" + out.topic().substr(0, 64) + "' does not match its " +
                    std::string(topic_name(out.sample_case())) + " sample");
  offset_ = at + nb + n + crc_bytes;
  ++records_;
  return true;
}

}  // namespace uavloc::recording
