#pragma once
// The .uavlog recording format (idl/recording.proto): a writer and a reader, no DDS.
//
// Layout: 8-byte magic "\x89UAVLOG\n", then the Header and the Records, each as a varint length
// followed by that many bytes of protobuf (protobuf's "delimited" form) and, from format version 2,
// the CRC-32C (Castagnoli, as iSCSI and ext4 use) of those bytes, 4 bytes little-endian. Version 1
// files (no checksums) are still read.
//
// Writer guarantees: the file holds the magic and the header as soon as the constructor returns;
// every write() appends one complete record to a user-space buffer, flush() hands the buffer to the
// kernel (so a killed process loses at most what was written since the last flush; the recorder
// flushes every 0.5 s), close() flushes and fsyncs. A write error (disk full) throws
// std::system_error naming the path; the records before it stay readable.
//
// Reader guarantees: errors throw FormatError whose message starts with the path:
// - not a recording (empty, bad magic, unreadable header, unsupported format_version);
// - a corrupt record, naming its byte offset: a length that cannot be a record's (over
//   kMaxRecordBytes, an over-long varint), a checksum that does not match its bytes (a flipped bit
//   anywhere: version 2), bytes that do not parse, no sample, or a topic name that does not match
//   the sample's type.
// A file that ends inside a record (the recorder was killed mid-write, the disk filled up) is not
// an error: next() returns false after the last complete record, truncated() is true and warning()
// says where and how much was lost.
// Thread-safety: none; one thread per Writer / Reader.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "recording.pb.h"

namespace uavloc::recording {

inline constexpr std::string_view kMagic{"\x89UAVLOG\n", 8};
inline constexpr uint32_t kFormatVersion = 2;     // what the Writer writes
inline constexpr uint32_t kOldestFormatVersion = 1;  // the oldest the Reader reads (no checksums)

// CRC-32C of `bytes`, continuing from `crc` (0 to start). Check value: "123456789" -> 0xE3069283.
uint32_t crc32c(std::string_view bytes, uint32_t crc = 0);
// No record comes near this (a ServiceHealth with 32 counters is < 2 KiB); a larger length is
// corruption, not a big record.
inline constexpr uint64_t kMaxRecordBytes = 1u << 20;
inline constexpr uint64_t kMaxHeaderBytes = 64u << 20;  // the station config text is inside

class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The DDS topic name of a record's sample type (the names of services/.../runtime/topics.hpp);
// empty for SAMPLE_NOT_SET.
std::string_view topic_name(Record::SampleCase c);
// The sample type of a topic name; SAMPLE_NOT_SET when the name is not a uavloc topic.
Record::SampleCase sample_case(std::string_view topic);
// Every topic, in the oneof's order.
const std::vector<std::string>& all_topics();

class Writer {
 public:
  // Creates `path` (refuses to replace an existing file unless `overwrite`) and writes the magic
  // and `header` (its format_version is set here). Throws std::system_error.
  Writer(const std::string& path, Header header, bool overwrite = false);
  ~Writer();  // close(), errors swallowed
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void write(const Record& r);
  void flush();
  void close();  // flush + fsync + close; idempotent

  const std::string& path() const { return path_; }
  uint64_t bytes() const { return bytes_; }  // file size once flushed
  uint64_t records() const { return records_; }

 private:
  void put(const google::protobuf::MessageLite& m);  // length, bytes, checksum
  [[noreturn]] void fail(const char* what) const;

  std::string path_;
  std::FILE* f_ = nullptr;
  std::string buf_;
  uint64_t bytes_ = 0;
  uint64_t records_ = 0;
};

class Reader {
 public:
  // Opens `path` and reads the magic and the header. Throws FormatError.
  explicit Reader(const std::string& path);

  const Header& header() const { return header_; }
  // Reads the next record into `out`; false at the end of the file or at a record cut short
  // (then truncated()). Throws FormatError on a corrupt record.
  bool next(Record& out);

  bool truncated() const { return truncated_; }
  const std::string& warning() const { return warning_; }
  uint64_t offset() const { return offset_; }  // byte offset of the next record
  uint64_t size() const { return size_; }      // file size in bytes
  uint64_t records() const { return records_; }
  const std::string& path() const { return path_; }
  bool checksummed() const { return header_.format_version() >= 2; }

 private:
  enum class Varint { kOk, kEof, kTooLong };
  Varint read_varint(uint64_t& v, uint64_t& nbytes);
  [[noreturn]] void corrupt(uint64_t at, const std::string& why) const;

  std::string path_;
  std::ifstream in_;
  Header header_;
  uint64_t offset_ = 0;
  uint64_t size_ = 0;
  uint64_t records_ = 0;
  bool truncated_ = false;
  bool done_ = false;
  std::string warning_;
  std::string body_;
};

}  // namespace uavloc::recording
