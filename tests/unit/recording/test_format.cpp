#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "uavloc/recording/format.hpp"
#include "uavloc/recording/summary.hpp"

namespace uavloc::recording {
namespace {

using ::testing::AnyOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    std::string t = (fs::temp_directory_path() / "uavloc-rec-test.XXXXXX").string();
    if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp");
    dir_ = t;
  }
  ~TempDir() { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

Header test_header() {
  Header h;
  h.set_uavloc_version("0.1.0");
  h.set_start_ns(1'700'000'000'123'456'789);
  h.set_hostname("station");
  h.add_command_line("uavloc-recorder");
  h.add_command_line("-o");
  h.add_command_line("x.uavlog");
  h.set_station_config("mission { mission_id: \"m\" }\n");
  h.set_dds_domain(42);
  return h;
}

Record range(int i) {
  Record r;
  r.set_topic("RangeSample");
  r.set_receive_ns(1'700'000'000'000'000'000 + int64_t{i} * 100'000'000);
  r.set_source_ns(r.receive_ns() - 1000);
  auto* s = r.mutable_range_sample();
  s->set_drone_id("drone1");
  s->set_gd_id(i % 2 ? "GD1" : "GD2");
  s->set_stamp_ns(r.receive_ns() - 5000);
  s->set_slant_m(20.0 + i * 0.01);
  s->set_quality(100);
  s->set_seq(static_cast<uint32_t>(i));
  s->set_source("lec");
  return r;
}

// Writes the header and n ranges; returns the byte offset of every record and the file size.
std::vector<uint64_t> write_ranges(const std::string& path, int n) {
  Writer w(path, test_header());
  for (int i = 0; i < n; ++i) w.write(range(i));
  w.close();
  // Offsets, recomputed independently of the reader: magic + header + each record.
  std::vector<uint64_t> at;
  auto delimited = [](const google::protobuf::MessageLite& m) {
    const uint64_t n = m.ByteSizeLong();
    uint64_t v = 1;
    for (uint64_t x = n; x >= 0x80; x >>= 7) ++v;
    return v + n + 4;  // + the CRC-32C
  };
  Header h = test_header();
  h.set_format_version(kFormatVersion);
  uint64_t off = kMagic.size() + delimited(h);
  for (int i = 0; i < n; ++i) {
    at.push_back(off);
    off += delimited(range(i));
  }
  at.push_back(off);
  return at;
}

// varint length, the bytes, their CRC-32C: one header or record of format version 2 (`crc` false:
// version 1's bare delimited form).
std::string framed(const std::string& body, bool crc = true) {
  std::string out;
  for (uint64_t v = body.size(); ; v >>= 7) {
    if (v < 0x80) {
      out.push_back(static_cast<char>(v));
      break;
    }
    out.push_back(static_cast<char>((v & 0x7F) | 0x80));
  }
  out += body;
  if (crc) {
    const uint32_t c = crc32c(body);
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((c >> (8 * i)) & 0xFF));
  }
  return out;
}

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(RecordingFormat, HeaderAndRecordsRoundTrip) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  const auto at = write_ranges(path, 50);
  EXPECT_EQ(fs::file_size(path), at.back());
  EXPECT_EQ(slurp(path).substr(0, 8), std::string("\x89UAVLOG\n", 8));

  Reader r(path);
  EXPECT_EQ(r.header().format_version(), kFormatVersion);
  EXPECT_EQ(r.header().hostname(), "station");
  EXPECT_EQ(r.header().start_ns(), 1'700'000'000'123'456'789);
  EXPECT_EQ(r.header().command_line_size(), 3);
  EXPECT_EQ(r.header().station_config(), "mission { mission_id: \"m\" }\n");
  EXPECT_EQ(r.offset(), at[0]);
  Record rec;
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(r.next(rec)) << i;
    EXPECT_EQ(rec.SerializeAsString(), range(i).SerializeAsString()) << i;
    EXPECT_TRUE(rec.has_source_ns());
    EXPECT_EQ(r.offset(), at[static_cast<size_t>(i) + 1]);
  }
  EXPECT_FALSE(r.next(rec));
  EXPECT_FALSE(r.truncated());
  EXPECT_TRUE(r.warning().empty());
  EXPECT_EQ(r.records(), 50u);
}

TEST(RecordingFormat, SourceTimestampIsOptional) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  {
    Writer w(path, test_header());
    Record x = range(0);
    x.clear_source_ns();
    w.write(x);
  }
  Reader r(path);
  Record rec;
  ASSERT_TRUE(r.next(rec));
  EXPECT_FALSE(rec.has_source_ns());
}

TEST(RecordingFormat, FlushedRecordsAreReadableWhileTheWriterIsOpen) {
  // What a SIGKILL leaves: everything up to the last flush.
  TempDir d;
  const auto path = d.file("a.uavlog");
  Writer w(path, test_header());
  for (int i = 0; i < 10; ++i) w.write(range(i));
  w.flush();
  w.write(range(10));  // buffered, not flushed: lost in a crash
  Reader r(path);
  Record rec;
  int n = 0;
  while (r.next(rec)) ++n;
  EXPECT_EQ(n, 10);
  EXPECT_FALSE(r.truncated());
  EXPECT_EQ(w.records(), 11u);
}

TEST(RecordingFormat, TruncatedFileIsReadUpToTheLastCompleteRecord) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  const auto at = write_ranges(path, 20);
  const std::string full = slurp(path);
  // Every cut inside the last record: in its length varint or its body.
  for (uint64_t cut = at[19] + 1; cut < at[20]; ++cut) {
    const auto cut_path = d.file("cut.uavlog");
    spit(cut_path, full.substr(0, cut));
    Reader r(cut_path);
    Record rec;
    int n = 0;
    while (r.next(rec)) ++n;
    EXPECT_EQ(n, 19) << "cut at " << cut;
    EXPECT_TRUE(r.truncated()) << "cut at " << cut;
    EXPECT_THAT(r.warning(), HasSubstr(cut_path + ": cut short at byte " + std::to_string(at[19])));
    EXPECT_THAT(r.warning(), HasSubstr("19 complete records"));
    EXPECT_FALSE(r.next(rec));  // stays at the end
  }
  // Cut exactly at a record boundary: a clean end, nothing lost.
  spit(d.file("even.uavlog"), full.substr(0, at[10]));
  Reader r(d.file("even.uavlog"));
  Record rec;
  int n = 0;
  while (r.next(rec)) ++n;
  EXPECT_EQ(n, 10);
  EXPECT_FALSE(r.truncated());
}

TEST(RecordingFormat, CutInsideTheHeaderIsAnError) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  const auto at = write_ranges(path, 1);
  const std::string full = slurp(path);
  for (uint64_t cut : {uint64_t{3}, uint64_t{9}, at[0] - 1}) {
    spit(path, full.substr(0, cut));
    EXPECT_THAT(error_of([&] { Reader r(path); }), HasSubstr(path + ": ")) << cut;
  }
  spit(path, full.substr(0, 3));
  EXPECT_THAT(error_of([&] { Reader r(path); }), HasSubstr("cut short inside the magic"));
  spit(path, full.substr(0, at[0] - 1));
  EXPECT_THAT(error_of([&] { Reader r(path); }), HasSubstr("cut short inside the header"));
}

TEST(RecordingFormat, BadMagicNamesThePath) {
  TempDir d;
  const auto path = d.file("notes.txt");
  spit(path, "GD1 0 -26\nGD2 30 -26\n");
  EXPECT_EQ(error_of([&] { Reader r(path); }),
            path + ": not a uavloc recording (bad magic: expected \\x89UAVLOG\\n)");
  spit(path, "");
  EXPECT_EQ(error_of([&] { Reader r(path); }), path + ": not a uavloc recording (empty file)");
  EXPECT_THAT(error_of([&] { Reader r(d.file("missing.uavlog")); }),
              HasSubstr(d.file("missing.uavlog") + ": cannot open"));
}

TEST(RecordingFormat, UnsupportedVersionIsRefused) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  Header h = test_header();
  h.set_format_version(kFormatVersion + 1);
  spit(path, std::string(kMagic) + framed(h.SerializeAsString()));
  EXPECT_THAT(error_of([&] { Reader r(path); }),
              HasSubstr("format version " + std::to_string(kFormatVersion + 1) + " is not supported"));
}

// RFC 3720 (iSCSI) B.4's CRC-32C test vectors and the common check value.
TEST(RecordingFormat, Crc32cMatchesThePublishedVectors) {
  EXPECT_EQ(crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(crc32c(std::string(32, '\0')), 0x8A9136AAu);
  EXPECT_EQ(crc32c(std::string(32, '\xff')), 0x62A8AB43u);
  std::string up, down;
  for (int i = 0; i < 32; ++i) {
    up.push_back(static_cast<char>(i));
    down.push_back(static_cast<char>(31 - i));
  }
  EXPECT_EQ(crc32c(up), 0x46DD794Eu);
  EXPECT_EQ(crc32c(down), 0x113FDB5Cu);
  EXPECT_EQ(crc32c(up.substr(10), crc32c(up.substr(0, 10))), crc32c(up));  // continues
}

// A flipped bit in a slant (the 26.069 -> 1.45e-307) is a corrupt record named by its
// offset, never a different number replayed; a flipped bit in the header is refused.
TEST(RecordingFormat, AFlippedBitIsACorruptRecord) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  const auto at = write_ranges(path, 5);
  std::string bytes = slurp(path);
  const double slant = range(2).range_sample().slant_m();
  const std::string pattern(reinterpret_cast<const char*>(&slant), sizeof slant);
  const auto p = bytes.find(pattern, at[2]);
  ASSERT_LT(p, at[3]);
  bytes[p + 7] = static_cast<char>(bytes[p + 7] ^ 0x40);  // the exponent's top bit
  spit(path, bytes);
  Record rec;
  Reader r(path);
  EXPECT_TRUE(r.checksummed());
  ASSERT_TRUE(r.next(rec));
  ASSERT_TRUE(r.next(rec));
  EXPECT_THAT(error_of([&] { r.next(rec); }),
              HasSubstr("corrupt record at byte " + std::to_string(at[2]) + ": checksum mismatch"));

  bytes = slurp(path);
  bytes[kMagic.size() + 3] = static_cast<char>(bytes[kMagic.size() + 3] ^ 0x01);
  spit(path, bytes);
  EXPECT_THAT(error_of([&] { Reader r2(path); }), AnyOf(HasSubstr("header's checksum does not match"),
                                                        HasSubstr("does not parse"), HasSubstr("not supported")));
}

// Version 1 files (before the checksums) are still read, record by record.
TEST(RecordingFormat, Version1FilesAreStillRead) {
  TempDir d;
  const auto path = d.file("old.uavlog");
  Header h = test_header();
  h.set_format_version(1);
  std::string bytes = std::string(kMagic) + framed(h.SerializeAsString(), false);
  for (int i = 0; i < 4; ++i) bytes += framed(range(i).SerializeAsString(), false);
  spit(path, bytes);
  Reader r(path);
  EXPECT_FALSE(r.checksummed());
  Record rec;
  int n = 0;
  while (r.next(rec)) EXPECT_EQ(rec.range_sample().seq(), static_cast<uint32_t>(n++));
  EXPECT_EQ(n, 4);
  EXPECT_FALSE(r.truncated());
}

TEST(RecordingFormat, CorruptLengthNamesTheByteOffset) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  const auto at = write_ranges(path, 20);
  std::string bytes = slurp(path);
  // Record 7's length becomes a 5-byte varint of ~34 GB.
  bytes.replace(at[7], 1, "\xff\xff\xff\xff\x7f");
  spit(path, bytes);
  Reader r(path);
  Record rec;
  for (int i = 0; i < 7; ++i) ASSERT_TRUE(r.next(rec));
  EXPECT_THAT(error_of([&] { r.next(rec); }),
              HasSubstr(path + ": corrupt record at byte " + std::to_string(at[7]) + ": length "));
  EXPECT_THAT(error_of([&] {
                Reader r2(path);
                while (r2.next(rec)) {
                }
              }),
              HasSubstr("7 good records before it"));

  // An over-long varint (11 continuation bytes).
  bytes = slurp(path);
  bytes.replace(at[7], 5, std::string(11, '\x80'));
  spit(path, bytes);
  EXPECT_THAT(
      error_of([&] {
        Reader r2(path);
        while (r2.next(rec)) {
        }
      }),
      HasSubstr("corrupt record at byte " + std::to_string(at[7]) + ": over-long length varint"));
}

TEST(RecordingFormat, CorruptBodyNamesTheByteOffset) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  const auto at = write_ranges(path, 5);
  const std::string good = slurp(path);
  Record rec;
  // Bytes that are not protobuf (an invalid wire type 7 tag) in record 2, with a matching checksum
  // (a writer's bug, not a flipped bit).
  auto splice = [&](size_t i, const std::string& body) {
    return good.substr(0, at[i]) + framed(body) + good.substr(at[i + 1]);
  };
  std::string body = range(2).SerializeAsString();
  body[0] = '\x0f';
  std::string bytes = splice(2, body);
  spit(path, bytes);
  EXPECT_THAT(error_of([&] {
                Reader r(path);
                while (r.next(rec)) {
                }
              }),
              HasSubstr("corrupt record at byte " + std::to_string(at[2]) + ": the "));
  // A record whose topic does not match its sample (a misaligned or rewritten record).
  body = range(3).SerializeAsString();
  const auto p = body.find("RangeSample");
  ASSERT_NE(p, std::string::npos);
  body.replace(p, 11, "RangeSamplf");
  spit(path, splice(3, body));
  EXPECT_THAT(error_of([&] {
                Reader r(path);
                while (r.next(rec)) {
                }
              }),
              HasSubstr("corrupt record at byte " + std::to_string(at[3]) +
                        ": topic 'RangeSamplf' does not match its RangeSample sample"));
  // A record with no sample.
  Record empty;
  empty.set_topic("RangeSample");
  std::string e = empty.SerializeAsString();
  bytes = good.substr(0, at[5]) + framed(e);
  spit(path, bytes);
  EXPECT_THAT(error_of([&] {
                Reader r(path);
                while (r.next(rec)) {
                }
              }),
              HasSubstr("corrupt record at byte " + std::to_string(at[5]) + ": no sample"));
}

TEST(RecordingFormat, WriterRefusesToReplaceAFileUnlessAsked) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  write_ranges(path, 3);
  try {
    Writer w(path, test_header());
    FAIL() << "replaced an existing recording";
  } catch (const std::system_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ": exists"));
  }
  { Writer w(path, test_header(), true); }
  Reader r(path);
  Record rec;
  EXPECT_FALSE(r.next(rec));
  EXPECT_THAT([&] { Writer w(d.file("no/such/dir.uavlog"), test_header()); },
              ::testing::Throws<std::system_error>());
}

TEST(RecordingSummary, SequenceGapsCountMissingSamples) {
  SeqRange r;
  EXPECT_EQ(r.gaps(), 0u);
  for (uint32_t seq : {5u, 6u, 9u, 7u}) r.add(seq);  // 8 missing, out of order is fine
  EXPECT_EQ(r.first, 5u);
  EXPECT_EQ(r.last, 9u);
  EXPECT_EQ(r.gaps(), 1u);
  r.add(8);
  EXPECT_EQ(r.gaps(), 0u);
}

TEST(RecordingFormat, TopicNames) {
  EXPECT_EQ(all_topics().size(), 7u);
  for (const auto& t : all_topics()) EXPECT_EQ(topic_name(sample_case(t)), t);
  EXPECT_EQ(sample_case("Nope"), Record::SAMPLE_NOT_SET);
  EXPECT_EQ(topic_name(Record::SAMPLE_NOT_SET), "");
}

TEST(RecordingSummary, CountsTopicsDronesGdsPhasesAndServices) {
  TempDir d;
  const auto path = d.file("a.uavlog");
  {
    Writer w(path, test_header());
    for (int i = 0; i < 6; ++i) w.write(range(i));
    Record g;
    g.set_topic("GroundTruth");
    g.set_receive_ns(1'700'000'000'000'000'000);
    g.mutable_ground_truth()->set_gd_id("GD9");
    w.write(g);
    for (auto phase : {PHASE_PLANNED, PHASE_FLYING, PHASE_FLYING, PHASE_DONE}) {
      Record m;
      m.set_topic("MissionState");
      m.set_receive_ns(1'700'000'002'000'000'000);  // 2 s after the first record
      m.mutable_mission_state()->set_mission_id("m1");
      m.mutable_mission_state()->set_phase(phase);
      w.write(m);
    }
    for (uint64_t v : {3u, 7u}) {
      Record h;
      h.set_topic("ServiceHealth");
      h.set_receive_ns(1'700'000'001'000'000'000);
      auto* s = h.mutable_service_health();
      s->set_service_id("gateway-uwb@x:1");
      s->set_kind("gateway-uwb");
      s->set_state(v == 3 ? SERVICE_RUNNING : SERVICE_STOPPING);
      auto* c = s->add_counters();
      c->set_name("published");
      c->set_value(v);
      w.write(h);
    }
    Record p;
    p.set_topic("DronePose");
    p.set_receive_ns(1'700'000'000'500'000'000);
    p.mutable_drone_pose()->set_drone_id("drone1");
    w.write(p);
  }
  Reader r(path);
  const Summary s = summarize(r);
  EXPECT_EQ(s.records, 14u);
  EXPECT_DOUBLE_EQ(s.duration_s(), 2.0);
  EXPECT_EQ(s.records_per_topic.at("RangeSample"), 6u);
  EXPECT_EQ(s.records_per_topic.at("MissionState"), 4u);
  EXPECT_EQ(s.records_per_topic.at("PositionEstimate"), 0u);
  EXPECT_EQ(s.ranges_per_gd.at("GD1"), 3u);
  EXPECT_EQ(s.drones.at("drone1").ranges.records, 6u);
  EXPECT_EQ(s.drones.at("drone1").ranges.gaps(), 0u);
  EXPECT_EQ(s.drones.at("drone1").poses.records, 1u);
  EXPECT_EQ(s.gds, (std::set<std::string>{"GD1", "GD2", "GD9"}));
  EXPECT_EQ(s.mission_phases, (std::vector<std::string>{"planned", "flying", "done"}));
  EXPECT_EQ(s.services.at("gateway-uwb@x:1").counters.at("published"), 7u);
  EXPECT_EQ(s.services.at("gateway-uwb@x:1").state, "stopping");
  EXPECT_EQ(s.bytes, fs::file_size(path));
  const std::string json = to_json(s);
  EXPECT_THAT(json,
              HasSubstr("\"topics\": {\"DronePose\": 1, \"DroneTruth\": 0, \"GroundTruth\": 1, "
                        "\"MissionState\": 4, \"PositionEstimate\": 0, \"RangeSample\": 6, "
                        "\"ServiceHealth\": 2}"));
  EXPECT_THAT(json, HasSubstr("\"gds\": {\"GD1\": 3, \"GD2\": 3, \"GD9\": 0}"));
  EXPECT_THAT(json,
              HasSubstr("\"drones\": {\"drone1\": {\"poses\": 1, \"ranges\": 6, \"truth\": 0, "
                        "\"pose_gaps\": 0, \"first_pose_seq\": 0, \"last_pose_seq\": 0, "
                        "\"range_gaps\": 0, \"first_range_seq\": 0, \"last_range_seq\": 5, "
                        "\"truth_gaps\": 0}}"));
  EXPECT_THAT(json, HasSubstr("\"phases\": [\"planned\", \"flying\", \"done\"]"));
  EXPECT_THAT(json, HasSubstr("\"counters\": {\"published\": 7}"));
  EXPECT_THAT(json, HasSubstr("\"truncated\": false"));
  const std::string text = to_text(s);
  EXPECT_THAT(text, HasSubstr("2.0 s of records, 14 records"));
  EXPECT_THAT(text, HasSubstr("m1: planned -> flying -> done"));
  EXPECT_THAT(text, HasSubstr("GD1 (3), GD2 (3), GD9 (0) ranges"));
}

}  // namespace
}  // namespace uavloc::recording
