#pragma once
// A simulated DWM1001 tag (PANS firmware) behind a pseudo-terminal, so that gateway_uwb runs
// unchanged against the simulated field.
//
// ShellTag opens a pty, sets the slave side raw (the line discipline must neither echo nor
// translate), and publishes the slave under `link_path` as a symlink (a stale symlink there is
// replaced; anything else at that path is an error; the link is removed again by the destructor
// if it still points to this pty). The tag keeps its own slave descriptor open for its lifetime,
// so the gateway may close and reopen the device without the pty hanging up; destroying the tag
// is what makes the device vanish for the gateway (it reads EIO / hang-up).
//
// Behaviour, as PANS (the DWM1001 Firmware API Guide and PANS shell output; docs/dwm1001.md):
//   TLV mode (as it boots): requests are TLV frames (type, length, value). dwm_loc_get (0C 00) is
//     answered with the latest epoch (40 01 00, 41 0D + the tag position, 49 <len> <count> + 20
//     bytes per anchor: distance in mm, quality 100), so polling twice within an epoch returns the
//     same epoch twice; dwm_pos_get (02 00) with 40 01 00 41 0D ...; any other type with 40 01 01.
//     Two '\r' (outside a frame) within a second print a banner ending with the prompt "dwm> " and
//     enter the shell. A partial request older than 500 ms is dropped.
//   Shell: typed characters are echoed; '\r' runs the line: "" prints the prompt, "lec" starts
//     streaming (the prompt is printed, so the first streamed line follows "dwm> "), "quit"
//     returns to TLV mode, "?"/"help" lists the commands, anything else prints an error.
//   Streaming: '\r' (Enter, or typing "lec" again) stops the stream and prints the prompt.
//   reset(): a reboot mid-flight: stream stopped, back in TLV mode, silent (nothing is printed).
// The expected interface (TagInterface) only decides what streaming() means -- the simulator takes
// off once the gateway reads the tag that way: kShell: lec streaming; kTlv: dwm_loc_get polled in
// the last second; kAuto: either.
// Output goes to the master through a bounded queue (a UART FIFO): what the pty cannot take now
// is written on later calls; past kMaxQueuedBytes new lines are dropped and counted.
//
// Thread-safety: one thread calls everything; streaming() and in_shell() may be read from others.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace uavloc::sim {

struct AnchorRange {
  uint16_t address;
  double distance_m;
};

// PANS ranges with at most this many anchors per epoch.
inline constexpr size_t kMaxAnchorsPerEpoch = 4;

enum class TagInterface : uint8_t { kAuto, kTlv, kShell };
// "auto", "tlv", "shell".
std::optional<TagInterface> parse_tag_interface(std::string_view name);

// One dwm_loc_get response as written on the wire (status ok, position (0,0,0) quality 0, then the
// 49 block: at most kMaxAnchorsPerEpoch anchors, distance rounded to mm, quality 100, anchor
// position 0 quality 0).
std::string format_loc_get(const std::vector<AnchorRange>& ranges);

// One lec line as written on the wire, "\r\n" included:
// "DIST,<n>,AN0,<addr 4 uppercase hex>,0.00,0.00,0.00,<dist 2 decimals>,...\r\n". Anchor positions
// are 0.00 because the tag does not know the GDs' positions. Only the first kMaxAnchorsPerEpoch
// ranges are written (callers order them by preference, e.g. nearest first).
std::string format_lec(const std::vector<AnchorRange>& ranges);

class ShellTag {
 public:
  static constexpr size_t kMaxQueuedBytes = 64 * 1024;
  static constexpr std::string_view kPrompt = "dwm> ";

  // Throws std::runtime_error (naming the path and the reason) when the pty or the link fails.
  explicit ShellTag(std::string link_path, TagInterface expect = TagInterface::kAuto);
  ~ShellTag();
  ShellTag(const ShellTag&) = delete;
  ShellTag& operator=(const ShellTag&) = delete;

  int master_fd() const { return master_; }
  const std::string& link_path() const { return link_path_; }
  const std::string& slave_path() const { return slave_path_; }

  // Non-blocking: processes whatever the gateway wrote, flushes queued output.
  void poll_input();
  // A new epoch: the latest for dwm_loc_get, and one lec line when streaming (silently dropped
  // otherwise). More than kMaxAnchorsPerEpoch ranges are truncated.
  void emit_epoch(const std::vector<AnchorRange>& ranges);
  // The module reboots: see above.
  void reset();
  // Writes raw bytes to the host (tests: garbage, a boot banner).
  void inject(std::string_view bytes);

  // Read by the expected interface (see above).
  bool streaming() const;
  bool lec_streaming() const { return mode_.load() == Mode::kStreaming; }
  bool tlv_polled() const;  // dwm_loc_get received within the last second
  bool in_shell() const { return mode_.load() != Mode::kTlv; }
  uint64_t lines_written() const { return lines_written_; }  // lec lines queued for the pty
  uint64_t lines_dropped() const { return lines_dropped_; }  // lec lines dropped, queue full
  uint64_t tlv_requests() const { return tlv_requests_; }    // dwm_loc_get requests answered

 private:
  enum class Mode : uint8_t { kTlv, kShell, kStreaming };

  void on_byte(char c);
  void on_tlv_byte(char c);
  void run_tlv(uint8_t type, std::string_view value);
  void run_command(const std::string& cmd);
  bool write_out(std::string_view s);  // false: queue full, dropped
  void flush();

  std::string link_path_;
  std::string slave_path_;
  int master_ = -1;
  int slave_ = -1;
  std::atomic<Mode> mode_{Mode::kTlv};
  std::string line_;  // the command being typed
  bool cr_pending_ = false;
  std::chrono::steady_clock::time_point last_cr_{};
  TagInterface expect_;
  std::string tlv_frame_;  // the TLV request being received
  std::chrono::steady_clock::time_point tlv_frame_start_{};
  std::vector<AnchorRange> latest_;
  std::atomic<int64_t> last_poll_ns_{0};  // steady clock, 0: never
  uint64_t tlv_requests_ = 0;
  std::string out_;
  uint64_t lines_written_ = 0;
  uint64_t lines_dropped_ = 0;
};

}  // namespace uavloc::sim
