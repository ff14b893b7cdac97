// The frame decoder on byte streams built with the generated library: v1 and v2 mixed, noise
// between frames, corrupted and truncated frames.
#include <gtest/gtest.h>

#include <random>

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
