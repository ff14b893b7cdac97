// The frame decoder on byte streams built with the generated library: v1 and v2 mixed, noise
// between frames, corrupted and truncated frames.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "uavloc/mavlink/decoder.hpp"

namespace uavloc::mav {
namespace {

std::vector<uint8_t> frame(mavlink_message_t& m) {
  std::vector<uint8_t> b(MAVLINK_MAX_PACKET_LEN);
  b.resize(mavlink_msg_to_send_buffer(b.data(), &m));
  return b;
}

std::vector<uint8_t> heartbeat(uint8_t sysid, bool v1 = false) {
  mavlink_status_t* st = mavlink_get_channel_status(MAVLINK_COMM_2);
  if (v1) {
    st->flags |= MAVLINK_STATUS_FLAG_OUT_MAVLINK1;
  } else {
    st->flags &= static_cast<uint8_t>(~MAVLINK_STATUS_FLAG_OUT_MAVLINK1);
  }
  mavlink_message_t m;
  mavlink_msg_heartbeat_pack_chan(sysid, 1, MAVLINK_COMM_2, &m, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, 0,
                                  0, MAV_STATE_ACTIVE);
  return frame(m);
}

std::vector<uint8_t> position(int32_t lat) {
  mavlink_get_channel_status(MAVLINK_COMM_2)->flags &= static_cast<uint8_t>(~MAVLINK_STATUS_FLAG_OUT_MAVLINK1);
  mavlink_message_t m;
  mavlink_msg_global_position_int_pack_chan(1, 1, MAVLINK_COMM_2, &m, 1000, lat, 123456789, 300000, 20000, 0, 0,
                                            0, 0);
  return frame(m);
}

void append(std::vector<uint8_t>& a, const std::vector<uint8_t>& b) { a.insert(a.end(), b.begin(), b.end()); }

std::vector<mavlink_message_t> decode(FrameDecoder& d, const std::vector<uint8_t>& bytes, size_t chunk) {
  std::vector<mavlink_message_t> out;
  for (size_t i = 0; i < bytes.size(); i += chunk) {
    d.feed(bytes.data() + i, std::min(chunk, bytes.size() - i), [&](const mavlink_message_t& m) { out.push_back(m); });
  }
  return out;
}

TEST(Decoder, MixedV1AndV2AcrossArbitraryChunks) {
  std::vector<uint8_t> s;
  append(s, heartbeat(1, true));
  append(s, position(431107000));
  append(s, heartbeat(1, false));
  for (size_t chunk : {size_t{1}, size_t{3}, size_t{7}, size_t{1000}}) {
    FrameDecoder d;
    const auto msgs = decode(d, s, chunk);
    ASSERT_EQ(msgs.size(), 3u) << "chunk " << chunk;
    EXPECT_EQ(msgs[0].magic, MAVLINK_STX_MAVLINK1);
    EXPECT_EQ(msgs[1].msgid, static_cast<uint32_t>(MAVLINK_MSG_ID_GLOBAL_POSITION_INT));
    EXPECT_EQ(mavlink_msg_global_position_int_get_lat(&msgs[1]), 431107000);
    EXPECT_EQ(msgs[2].magic, MAVLINK_STX);
    EXPECT_EQ(d.stats().frames_v1, 1u);
    EXPECT_EQ(d.stats().frames_v2, 2u);
    EXPECT_EQ(d.stats().bytes, s.size());
  }
}

TEST(Decoder, BadCrcIsCountedAndTheNextFrameStillArrives) {
  auto bad = position(1);
  bad[12] ^= 0x5A;  // corrupt the payload: CRC no longer matches
  std::vector<uint8_t> s;
  append(s, bad);
  append(s, position(2));
  FrameDecoder d;
  const auto msgs = decode(d, s, 1);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(mavlink_msg_global_position_int_get_lat(&msgs[0]), 2);
  EXPECT_EQ(d.stats().crc_errors, 1u);
}

TEST(Decoder, GarbageAndTruncatedFramesResynchronise) {
  std::mt19937 rng(42);
  std::vector<uint8_t> s;
  int expected = 0;
  for (int i = 0; i < 200; ++i) {
    const int n = static_cast<int>(rng() % 40);
    for (int k = 0; k < n; ++k) {
      uint8_t b = static_cast<uint8_t>(rng());
      if (b == MAVLINK_STX || b == MAVLINK_STX_MAVLINK1) b = 0x00;  // start bytes only from frames
      s.push_back(b);
    }
    if (i % 5 == 4) {
      auto t = position(i);
      t.resize(t.size() / 2);  // truncated frame
      append(s, t);
      // The decoder may consume the next frame's start while completing the truncated one, so
      // pad with non-start bytes long enough to finish any pending frame.
      s.insert(s.end(), 300, 0x00);
    } else {
      append(s, position(i));
      ++expected;
    }
  }
  FrameDecoder d;
  const auto msgs = decode(d, s, 13);
  EXPECT_EQ(static_cast<int>(msgs.size()), expected);
  for (const auto& m : msgs) EXPECT_EQ(m.msgid, static_cast<uint32_t>(MAVLINK_MSG_ID_GLOBAL_POSITION_INT));
  EXPECT_GE(d.stats().crc_errors, 1u);
}

TEST(Decoder, RandomBytesNeverCrash) {
  std::mt19937 rng(7);
  std::vector<uint8_t> s(200000);
  for (auto& b : s) b = static_cast<uint8_t>(rng());
  FrameDecoder d;
  size_t n = 0;
  d.feed(s.data(), s.size(), [&](const mavlink_message_t&) { ++n; });
  EXPECT_EQ(d.stats().bytes, s.size());
  EXPECT_LT(n, 5u);  // a random frame with a valid CRC is possible but vanishingly rare
}

TEST(Decoder, SequenceGapsCountAsDrops) {
  std::vector<uint8_t> s;
  std::vector<std::vector<uint8_t>> frames;
  for (int i = 0; i < 10; ++i) frames.push_back(position(i));
  for (int i = 0; i < 10; ++i) {
    if (i == 3 || i == 4) continue;  // lost on the link
    append(s, frames[static_cast<size_t>(i)]);
  }
  FrameDecoder d;
  decode(d, s, 64);
  EXPECT_EQ(d.stats().frames, 8u);
  EXPECT_EQ(d.stats().dropped, 2u);
}

}  // namespace
}  // namespace uavloc::mav

// Issue 15: a start byte in garbage must not swallow the good frames after it.
namespace uavloc::mav {
namespace {

// The probe: 20 bytes of garbage holding a MAVLink 1 start byte whose length field (0xF0)
// claims the next 240 bytes.
std::vector<uint8_t> false_start() {
  std::vector<uint8_t> g{0x01, 0x02, 0xFE, 0xF0};
  for (uint8_t i = 0; g.size() < 20; ++i) g.push_back(static_cast<uint8_t>(0x30 + i));
  return g;
}

TEST(DecoderResync, AStreamRescansAfterAFalseStartAndLosesNoGoodFrame) {
  std::vector<uint8_t> s = false_start();
  for (int i = 0; i < 7; ++i) append(s, position(431107000 + i));
  // A v2 false start too (0xFD with a plausible header), then more frames.
  append(s, {0xFD, 0x09, 0x00, 0x00, 0x07});
  for (int i = 7; i < 10; ++i) append(s, position(431107000 + i));
  for (size_t chunk : {size_t{1}, size_t{5}, size_t{64}, size_t{4096}}) {
    FrameDecoder d;
    const auto msgs = decode(d, s, chunk);
    ASSERT_EQ(msgs.size(), 10u) << "chunk " << chunk;
    for (int i = 0; i < 10; ++i) EXPECT_EQ(mavlink_msg_global_position_int_get_lat(&msgs[i]), 431107000 + i);
    EXPECT_GE(d.stats().resyncs, 1u);
  }
}

TEST(DecoderResync, EveryDatagramStartsAFreshParse) {
  // Over UDP the garbage is its own datagram; without the reset its false start would take the
  // next datagrams' frames as payload.
  std::vector<std::vector<uint8_t>> datagrams{false_start()};
  for (int i = 0; i < 7; ++i) datagrams.push_back(position(431107000 + i));
  // A datagram with a frame cut short, then one with two whole frames.
  auto cut = position(1);
  cut.resize(cut.size() / 2);
  datagrams.push_back(cut);
  auto two = position(431107007);
  append(two, position(431107008));
  datagrams.push_back(two);
  FrameDecoder d;
  std::vector<mavlink_message_t> out;
  for (const auto& g : datagrams)
    d.feed_datagram(g.data(), g.size(), [&](const mavlink_message_t& m) { out.push_back(m); });
  ASSERT_EQ(out.size(), 9u);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(mavlink_msg_global_position_int_get_lat(&out[i]), 431107000 + i);
  EXPECT_GE(d.stats().truncated, 2u);  // the false start's datagram and the cut frame
}

TEST(DecoderResync, RandomGarbageWithStartBytesBetweenFramesLosesNone) {
  std::mt19937 rng(15);
  std::vector<uint8_t> s;
  const int frames = 300;
  for (int i = 0; i < frames; ++i) {
    const int junk = static_cast<int>(rng() % 40);
    for (int j = 0; j < junk; ++j) {
      const uint32_t r = rng();
      s.push_back(r % 5 == 0 ? (r % 2 ? 0xFE : 0xFD) : static_cast<uint8_t>(r >> 8));
    }
    append(s, position(431107000 + i));
  }
  // The stream goes on: a false start near the end may still wait for its declared length (up to
  // 280 bytes) before its bad CRC sends the decoder back over what it held.
  s.insert(s.end(), 300, 0x00);
  FrameDecoder d;
  std::set<int32_t> lats;
  for (const auto& m : decode(d, s, 17))
    if (m.msgid == MAVLINK_MSG_ID_GLOBAL_POSITION_INT) lats.insert(mavlink_msg_global_position_int_get_lat(&m));
  int found = 0;
  for (int i = 0; i < frames; ++i) found += lats.count(431107000 + i);
  EXPECT_EQ(found, frames);
}

}  // namespace
}  // namespace uavloc::mav
