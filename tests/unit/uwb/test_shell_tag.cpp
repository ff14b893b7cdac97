// The simulated tag on its own, driven through its pty exactly as a host would.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "test_helpers.hpp"
#include "uavloc/uwb/serial_port.hpp"
#include "uwb_tag.hpp"

namespace uavloc::uwb {
namespace {

using sim::AnchorRange;
using sim::ShellTag;
using testing::contains;
using testing::read_until;
using testing::temp_link;

TEST(FormatLec, WritesUppercaseHexAndTwoDecimals) {
  EXPECT_EQ(sim::format_lec({{0x1A01, 3.14159}, {0x00ab, 12.5}}),
            "DIST,2,AN0,1A01,0.00,0.00,0.00,3.14,AN1,00AB,0.00,0.00,0.00,12.50\r\n");
  EXPECT_EQ(sim::format_lec({}), "DIST,0\r\n");
}

TEST(FormatLec, KeepsAtMostFourAnchors) {
  const std::string s = sim::format_lec({{1, 1.0}, {2, 2.0}, {3, 3.0}, {4, 4.0}, {5, 5.0}});
  EXPECT_EQ(s.substr(0, 7), "DIST,4,");
  EXPECT_TRUE(contains(s, ",AN3,0004,"));
  EXPECT_FALSE(contains(s, "0005"));
}

TEST(FormatLocGet, WritesTheTlvLayout) {
  const std::string r = sim::format_loc_get({{0x1A01, 3.4567}});
  ASSERT_EQ(r.size(), 21u + 20u);
  EXPECT_EQ(r.substr(0, 5), std::string("\x40\x01\x00\x41\x0D", 5));
  EXPECT_EQ(r.substr(18, 3), std::string("\x49\x15\x01", 3));
  EXPECT_EQ(r.substr(21, 7), std::string("\x01\x1A\x81\x0D\x00\x00\x64", 7));  // 3457 mm, q 100
  EXPECT_EQ(sim::format_loc_get({{1, 1}, {2, 2}, {3, 3}, {4, 4}, {5, 5}}).size(), 21u + 80u);
}

TEST(ShellTag, ResetReturnsToSilentTlvMode) {
  const std::string link = temp_link("reset");
  ShellTag tag(link, sim::TagInterface::kShell);
  std::string err;
  auto host = SerialPort::open(link, 115200, &err);
  ASSERT_TRUE(host) << err;
  ASSERT_TRUE(write_all(host->fd(), "\r\rlec\r"));
  ASSERT_TRUE(testing::pump_until([&] { return tag.streaming(); }, [&] { tag.poll_input(); }));
  tag.reset();
  EXPECT_FALSE(tag.in_shell());
  EXPECT_FALSE(tag.streaming());
  // Polled over TLV, a tag expecting the shell still does not count as read.
  ASSERT_TRUE(write_all(host->fd(), std::string("\x0C\x00", 2)));
  ASSERT_TRUE(testing::pump_until([&] { return tag.tlv_polled(); }, [&] { tag.poll_input(); }));
  EXPECT_FALSE(tag.streaming());
  EXPECT_EQ(sim::parse_tag_interface("tlv"), sim::TagInterface::kTlv);
  EXPECT_FALSE(sim::parse_tag_interface("lines"));
}

TEST(ShellTag, PublishesTheSlaveAsASymlinkAndRemovesIt) {
  const std::string link = temp_link("link");
  std::string slave;
  {
    ShellTag tag(link);
    slave = tag.slave_path();
    char buf[256] = {};
    ASSERT_GT(::readlink(link.c_str(), buf, sizeof buf - 1), 0);
    EXPECT_EQ(std::string(buf), slave);
    EXPECT_EQ(tag.link_path(), link);
  }
  struct stat st {};
  EXPECT_NE(::lstat(link.c_str(), &st), 0);
}

TEST(ShellTag, ReplacesAStaleLinkButNeverARegularFile) {
  const std::string link = temp_link("stale");
  ASSERT_EQ(::symlink("/nonexistent/pts", link.c_str()), 0);
  {
    ShellTag tag(link);
    char buf[256] = {};
    ASSERT_GT(::readlink(link.c_str(), buf, sizeof buf - 1), 0);
    EXPECT_EQ(std::string(buf), tag.slave_path());
  }
  const std::string file = temp_link("file");
  std::ofstream(file) << "keep me";
  EXPECT_THROW(ShellTag tag(file), std::runtime_error);
  std::ifstream in(file);
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "keep me");
  ::unlink(file.c_str());
}

TEST(ShellTag, BehavesLikeThePansShell) {
  const std::string link = temp_link("shell");
  ShellTag tag(link);
  std::string err;
  auto host = SerialPort::open(link, 115200, &err);
  ASSERT_TRUE(host) << err;
  const int fd = host->fd();
  EXPECT_FALSE(tag.in_shell());

  // TLV mode: dwm_loc_get is answered (no epoch yet: no anchor), unknown types get error 1.
  ASSERT_TRUE(write_all(fd, std::string("\x0C\x00", 2)));
  const std::string none = read_until(fd, &tag, [](const std::string& s) { return s.size() >= 21; });
  EXPECT_EQ(none, std::string("\x40\x01\x00\x41\x0D", 5) + std::string(13, '\0') + std::string("\x49\x01\x00", 3));
  ASSERT_TRUE(write_all(fd, std::string("\x77\x00", 2)));
  EXPECT_EQ(read_until(fd, &tag, [](const std::string& s) { return s.size() >= 3; }), std::string("\x40\x01\x01", 3));
  EXPECT_EQ(tag.tlv_requests(), 1u);
  EXPECT_TRUE(tag.tlv_polled());
  EXPECT_FALSE(tag.in_shell());
  // Two CRs in a row (outside a frame) enter the shell.
  ASSERT_TRUE(write_all(fd, "\r\r"));
  ASSERT_TRUE(write_all(fd, "help\r"));
  const std::string banner = read_until(fd, &tag, [](const std::string& s) {
    // Until the echo of "help" and its answer's prompt: the banner alone also holds "help\r\n"
    // (its "? or help" line) and ends with a prompt.
    return contains(s, "dwm> help\r\n") && s.size() >= 5 && s.substr(s.size() - 5) == "dwm> ";
  });
  EXPECT_EQ(banner.rfind("DWM1001 TWR Real Time Location System\r\n", 0), 0u) << banner;
  EXPECT_TRUE(contains(banner, "Help      :  ? or help\r\n\r\ndwm> help\r\n")) << banner;
  EXPECT_EQ(banner.find("DWM1001", 1), std::string::npos) << "banner printed twice";
  EXPECT_TRUE(tag.in_shell());
  EXPECT_FALSE(tag.streaming());

  // lec: echo, prompt, then streaming.
  ASSERT_TRUE(write_all(fd, "lec\r"));
  const std::string echo = read_until(fd, &tag, [&](const std::string& s) { return s == "lec\r\ndwm> "; });
  EXPECT_EQ(echo, "lec\r\ndwm> ");
  EXPECT_TRUE(tag.streaming());
  tag.emit_epoch({{0x1A01, 3.44}, {0x1A02, 7.0}});
  const std::string line = read_until(fd, &tag, [](const std::string& s) { return contains(s, "\r\n"); });
  EXPECT_EQ(line, "DIST,2,AN0,1A01,0.00,0.00,0.00,3.44,AN1,1A02,0.00,0.00,0.00,7.00\r\n");
  EXPECT_EQ(tag.lines_written(), 1u);

  // Enter stops the stream; epochs are then dropped silently.
  ASSERT_TRUE(write_all(fd, "\r"));
  EXPECT_EQ(read_until(fd, &tag, [](const std::string& s) { return s == "dwm> "; }), "dwm> ");
  EXPECT_FALSE(tag.streaming());
  tag.emit_epoch({{0x1A01, 3.44}});
  EXPECT_EQ(tag.lines_written(), 1u);

  // Unknown commands are answered; quit returns to TLV mode.
  ASSERT_TRUE(write_all(fd, "les\r"));
  EXPECT_TRUE(contains(read_until(fd, &tag, [](const std::string& s) { return contains(s, "dwm> "); }),
                       "unknown command"));
  ASSERT_TRUE(write_all(fd, "quit\r"));
  EXPECT_EQ(read_until(fd, &tag, [](const std::string& s) { return s == "quit\r\n"; }), "quit\r\n");
  EXPECT_FALSE(tag.in_shell());
}

}  // namespace
}  // namespace uavloc::uwb
