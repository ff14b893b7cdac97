#include <gtest/gtest.h>

#include "uavloc/mavlink/url.hpp"

namespace uavloc::mav {
namespace {

TEST(Url, GoodUrls) {
  auto e = parse_url("udpin://0.0.0.0:14550");
  EXPECT_EQ(e.transport, Transport::kUdpIn);
  EXPECT_EQ(e.host, "0.0.0.0");
  EXPECT_EQ(e.port, 14550);
  e = parse_url("udpin://:14551");
  EXPECT_EQ(e.host, "0.0.0.0");
  e = parse_url("udpout://127.0.0.1:14550");
  EXPECT_EQ(e.transport, Transport::kUdpOut);
  e = parse_url("tcp://localhost:5760");
  EXPECT_EQ(e.transport, Transport::kTcp);
  EXPECT_EQ(e.host, "localhost");
  EXPECT_EQ(e.port, 5760);
  e = parse_url("serial:///dev/ttyACM0:57600");
  EXPECT_EQ(e.transport, Transport::kSerial);
  EXPECT_EQ(e.device, "/dev/ttyACM0");
  EXPECT_EQ(e.baud, 57600u);
  e = parse_url("serial:///dev/serial/by-id/usb-3D_Robotics_PX4_FMU-if00");
  EXPECT_EQ(e.device, "/dev/serial/by-id/usb-3D_Robotics_PX4_FMU-if00");
  EXPECT_EQ(e.baud, 57600u);
  EXPECT_EQ(parse_url("udpout://10.0.0.2:14550").str(), "udpout://10.0.0.2:14550");
}

TEST(Url, BadUrlsSayWhy) {
  const auto msg = [](const char* u) {
    try {
      parse_url(u);
    } catch (const UrlError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("127.0.0.1:14550").find("missing scheme"), std::string::npos);
  EXPECT_NE(msg("udp://1.2.3.4:5").find("unknown scheme 'udp'"), std::string::npos);
  EXPECT_NE(msg("udpout://:14550").find("missing host"), std::string::npos);
  EXPECT_NE(msg("udpin://0.0.0.0").find("missing :PORT"), std::string::npos);
  EXPECT_NE(msg("udpin://0.0.0.0:0").find("port must be"), std::string::npos);
  EXPECT_NE(msg("udpin://0.0.0.0:70000").find("port must be"), std::string::npos);
  EXPECT_NE(msg("tcp://h:12x").find("port must be"), std::string::npos);
  EXPECT_NE(msg("serial://ttyACM0:57600").find("absolute path"), std::string::npos);
  EXPECT_NE(msg("serial:///dev/ttyACM0:fast").find("baud"), std::string::npos);
}

}  // namespace
}  // namespace uavloc::mav
