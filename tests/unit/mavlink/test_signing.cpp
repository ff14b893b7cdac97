// MAVLink 2 signing: frames signed by the generated library (mavlink_msg_*_pack_status with a
// Signing attached) through the decoder verifying with the same or another key; replays built by
// feeding the same bytes again or older frames after newer ones; the key file formats.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <fstream>
#include <optional>

#include "uavloc/mavlink/decoder.hpp"
#include "uavloc/mavlink/signing.hpp"

namespace uavloc::mav {
namespace {

using Bytes = std::vector<uint8_t>;

constexpr int64_t kNow = 1'766'400'000'000'000'000;  // 2025-12-22 (UTC ns)
constexpr int64_t kSecond = 1'000'000'000;

SigningKey key(uint8_t seed) {
  SigningKey k{};
  for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<uint8_t>(seed + 7 * i);
  return k;
}

// One sender: its own status (sequence numbers) and, unless unsigned, its Signing.
struct Sender {
  explicit Sender(std::optional<SigningKey> k, uint8_t link_id = 3, int64_t clock_ns = kNow, uint8_t sysid = 1)
      : sysid(sysid) {
    if (k) {
      signing = std::make_shared<Signing>(*k, link_id, false, clock_ns);
      signing->attach(status);
    }
  }
  Bytes position(int32_t lat, bool v1 = false) {
    if (v1) status.flags |= MAVLINK_STATUS_FLAG_OUT_MAVLINK1;
    mavlink_message_t m;
    mavlink_msg_global_position_int_pack_status(sysid, 1, &status, &m, 1000, lat, 123456789, 300000, 20000, 0, 0,
                                                0, 0);
    status.flags &= static_cast<uint8_t>(~MAVLINK_STATUS_FLAG_OUT_MAVLINK1);
    Bytes b(MAVLINK_MAX_PACKET_LEN);
    b.resize(mavlink_msg_to_send_buffer(b.data(), &m));
    return b;
  }
  uint8_t sysid;
  mavlink_status_t status{};
  std::shared_ptr<Signing> signing;
};

struct Received {
  std::vector<int32_t> lats;
  std::vector<SigningReject> rejects;
};

Received feed(FrameDecoder& d, const std::vector<Bytes>& frames) {
  Received r;
  for (const auto& f : frames) {
    d.feed(
        f.data(), f.size(),
        [&](const mavlink_message_t& m) { r.lats.push_back(mavlink_msg_global_position_int_get_lat(&m)); },
        [&](SigningReject why, const mavlink_message_t&) { r.rejects.push_back(why); });
  }
  return r;
}

FrameDecoder verifier(const SigningKey& k, bool require, int64_t clock_ns = kNow) {
  return FrameDecoder(std::make_shared<Signing>(k, 0, require, clock_ns));
}

TEST(Signing, SignedFramesWithTheRightKeyArrive) {
  Sender s(key(1));
  const Bytes f1 = s.position(10), f2 = s.position(20);
  ASSERT_EQ(f1.size(), f2.size());
  EXPECT_TRUE(f1[2] & MAVLINK_IFLAG_SIGNED);  // incompat_flags: the library signed it
  for (bool require : {false, true}) {
    auto d = verifier(key(1), require);
    const auto r = feed(d, {f1, f2});
    EXPECT_EQ(r.lats, (std::vector<int32_t>{10, 20})) << "require " << require;
    EXPECT_TRUE(r.rejects.empty());
    EXPECT_EQ(d.stats().signed_frames, 2u);
    EXPECT_EQ(d.stats().signature_errors, 0u);
  }
}

TEST(Signing, WrongKeyIsRejectedAsBadSignatureEvenWhenUnsignedFramesAreAccepted) {
  // The library lets accept_unsigned_callback override a failed check too: ours must not.
  Sender s(key(1));
  const Bytes f1 = s.position(10), f2 = s.position(20);
  for (bool require : {false, true}) {
    auto d = verifier(key(2), require);
    const auto r = feed(d, {f1, f2});
    EXPECT_TRUE(r.lats.empty()) << "require " << require;
    EXPECT_EQ(r.rejects, (std::vector<SigningReject>{SigningReject::kBadSignature, SigningReject::kBadSignature}));
    EXPECT_EQ(d.stats().bad_signature, 2u);
    EXPECT_EQ(d.stats().signature_errors, 2u);
    EXPECT_EQ(d.stats().frames, 0u);
  }
}

TEST(Signing, AlteredSignatureOrLinkIdIsRejected) {
  Sender s(key(1));
  Bytes sig = s.position(10), link = s.position(20);
  sig.back() ^= 0x01;                       // the last of the 6 signature bytes
  link[link.size() - 13] ^= 0x01;           // the link id (signature block: link id, 6 timestamp, 6 signature)
  auto d = verifier(key(1), false);
  const auto r = feed(d, {sig, link, s.position(30)});
  EXPECT_EQ(r.lats, (std::vector<int32_t>{30}));
  EXPECT_EQ(d.stats().bad_signature, 2u);
  EXPECT_EQ(d.stats().crc_errors, 0u);  // the CRC does not cover the signature block
}

TEST(Signing, UnsignedFramesAreAcceptedAndCountedUnlessSigningIsRequired) {
  Sender u(std::nullopt);
  const Bytes v2 = u.position(1), v1 = u.position(2, /*v1=*/true);
  ASSERT_EQ(v1[0], MAVLINK_STX_MAVLINK1);
  {
    auto d = verifier(key(1), false);
    const auto r = feed(d, {v2, v1});
    EXPECT_EQ(r.lats, (std::vector<int32_t>{1, 2}));
    EXPECT_EQ(d.stats().unsigned_accepted, 2u);
    EXPECT_EQ(d.stats().signature_errors, 0u);
  }
  {
    auto d = verifier(key(1), true);
    const auto r = feed(d, {v2, v1});
    EXPECT_TRUE(r.lats.empty());
    EXPECT_EQ(r.rejects, (std::vector<SigningReject>{SigningReject::kUnsigned, SigningReject::kUnsigned}));
    EXPECT_EQ(d.stats().unsigned_rejected, 2u);
    EXPECT_EQ(d.stats().unsigned_accepted, 0u);
  }
}

TEST(Signing, AnUnsignedFrameAfterABadlySignedOneIsStillJudgedAsUnsigned) {
  Sender bad(key(9)), u(std::nullopt), good(key(1), 5);
  auto d = verifier(key(1), false);
  const auto r = feed(d, {bad.position(1), u.position(2), good.position(3), u.position(4)});
  EXPECT_EQ(r.lats, (std::vector<int32_t>{2, 3, 4}));
  EXPECT_EQ(d.stats().bad_signature, 1u);
  EXPECT_EQ(d.stats().unsigned_accepted, 2u);
}

TEST(Signing, ReplayedFrameWithTheSameOrAnOlderTimestampIsRejected) {
  Sender s(key(1));
  const Bytes f1 = s.position(1), f2 = s.position(2), f3 = s.position(3);
  auto d = verifier(key(1), false);
  const auto r = feed(d, {f1, f1, f2, f1, f3, f3});
  EXPECT_EQ(r.lats, (std::vector<int32_t>{1, 2, 3}));
  EXPECT_EQ(r.rejects, (std::vector<SigningReject>{SigningReject::kReplay, SigningReject::kReplay,
                                                   SigningReject::kReplay}));
  EXPECT_EQ(d.stats().replayed, 3u);
}

TEST(Signing, IncreasingTimestampsAreAcceptedAcrossClockJumps) {
  Sender s(key(1));
  auto ours = std::make_shared<Signing>(key(1), 0, true, kNow);
  FrameDecoder d(ours);
  std::vector<Bytes> frames;
  for (int i = 0; i < 5; ++i) {
    s.signing->advance_clock(kNow + i * 10 * kSecond);  // the sender's clock moves on between frames
    frames.push_back(s.position(i));
  }
  const auto r = feed(d, frames);
  EXPECT_EQ(r.lats, (std::vector<int32_t>{0, 1, 2, 3, 4}));
  // Our clock follows the newest accepted timestamp: what we sign next is newer than all of them.
  EXPECT_GE(ours->timestamp(), signing_timestamp(kNow + 40 * kSecond));
}

TEST(Signing, StreamsAreSeparatePerSystemComponentAndLinkId) {
  Sender a(key(1), 3, kNow + 20 * kSecond), b(key(1), 4, kNow), c(key(1), 3, kNow, /*sysid=*/2);
  auto d = verifier(key(1), true);
  // b and c are older than a's last frame but are streams of their own: not replays.
  const auto r = feed(d, {a.position(1), b.position(2), c.position(3)});
  EXPECT_EQ(r.lats, (std::vector<int32_t>{1, 2, 3}));
}

TEST(Signing, NewStreamMoreThanAMinuteBehindOurClockIsRejected) {
  auto d = verifier(key(1), false, kNow);
  Sender old(key(1), 3, kNow - 61 * kSecond), recent(key(1), 4, kNow - 59 * kSecond);
  const auto r = feed(d, {old.position(1), recent.position(2)});
  EXPECT_EQ(r.lats, (std::vector<int32_t>{2}));
  EXPECT_EQ(r.rejects, (std::vector<SigningReject>{SigningReject::kStaleTimestamp}));
  EXPECT_EQ(d.stats().stale_timestamp, 1u);
}

TEST(Signing, WithoutASigningStateSignaturesAreIgnored) {
  Sender s(key(1));
  FrameDecoder d;
  const auto r = feed(d, {s.position(1), s.position(2)});
  EXPECT_EQ(r.lats, (std::vector<int32_t>{1, 2}));
  EXPECT_EQ(d.stats().signed_frames, 2u);
}

TEST(Signing, TimestampIsTenMicrosecondUnitsSince2015) {
  constexpr int64_t k2015 = 1'420'070'400LL * kSecond;
  EXPECT_EQ(signing_timestamp(k2015), 0u);
  EXPECT_EQ(signing_timestamp(k2015 + kSecond), 100'000u);
  EXPECT_EQ(signing_timestamp(k2015 - kSecond), 0u);
  Signing s(key(1), 0, false, k2015 + kSecond);
  s.advance_clock(k2015);  // never back
  EXPECT_EQ(s.timestamp(), 100'000u);
  s.advance_clock(k2015 + 2 * kSecond);
  EXPECT_EQ(s.timestamp(), 200'000u);
}

std::string write_temp(const std::string& contents) {
  char path[] = "/tmp/uavloc-key-XXXXXX";
  const int fd = mkstemp(path);
  EXPECT_GE(fd, 0);
  ::close(fd);
  std::ofstream(path, std::ios::binary) << contents;
  return path;
}

TEST(SigningKeyFile, RawBytesAndHexDigitsGiveTheSameKey) {
  const SigningKey k = key(0xA0);
  const std::string raw(k.begin(), k.end());
  std::string hex;
  for (uint8_t b : k) {
    char h[3];
    std::snprintf(h, sizeof h, "%02x", b);
    hex += h;
  }
  std::string upper = hex;
  for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const std::string& contents : {raw, hex, hex + "\n", "  " + upper + "\r\n"}) {
    const std::string p = write_temp(contents);
    EXPECT_EQ(load_signing_key(p), k) << contents.size() << " bytes";
    std::remove(p.c_str());
  }
  // 32 raw bytes that happen to end in a newline are still raw.
  SigningKey nl = k;
  nl[31] = '\n';
  EXPECT_EQ(parse_signing_key(std::string(nl.begin(), nl.end())), nl);
}

TEST(SigningKeyFile, MalformedFilesAreClearErrors) {
  const auto error = [](const std::string& contents) {
    const std::string p = write_temp(contents);
    std::string what;
    try {
      load_signing_key(p);
    } catch (const std::runtime_error& e) {
      what = e.what();
    }
    std::remove(p.c_str());
    EXPECT_NE(what.find(p), std::string::npos) << what;  // names the file
    return what;
  };
  EXPECT_NE(error("secret\n").find("got 6 bytes"), std::string::npos);
  EXPECT_NE(error(std::string(31, 'x')).find("32 raw bytes or 64 hex digits"), std::string::npos);
  EXPECT_NE(error(std::string(64, 'g')).find("not hex digits"), std::string::npos);
  EXPECT_NE(error(std::string(32, '\0')).find("all zeros"), std::string::npos);
  EXPECT_NE(error(std::string(64, '0')).find("all zeros"), std::string::npos);
  EXPECT_THROW(load_signing_key("/nonexistent/uavloc.key"), std::runtime_error);
}

}  // namespace
}  // namespace uavloc::mav
