#pragma once
// Who may publish and subscribe what on the uavloc bus, and who a participant says it is.
//
// The table is deploy/security/access.table, embedded at build time: the same text uavloc-certs
// turns into the signed DDS Security permissions, so the two checks cannot disagree. Pure logic:
// no DDS here (the readers' checks that use it are in admission.hpp).
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace uavloc::access {

// The uavloc topics (idl/uavloc.idl), the names a table may use.
const std::vector<std::string>& topics();

struct Grant {
  std::string kind;            // service kind: ServiceHealth.kind and the certificate's CN
  std::set<std::string> pub;   // topics it may write (its own ServiceHealth is implied)
  std::set<std::string> sub;   // topics it may read (every topic for `*`)
};

class Table {
 public:
  // Throws std::invalid_argument naming the line for an unknown topic, a duplicate kind or a
  // malformed line.
  static Table parse(std::string_view text);
  static const Table& builtin();  // the embedded deploy/security/access.table

  const std::vector<Grant>& grants() const { return grants_; }
  const Grant* find(std::string_view kind) const;
  bool may_publish(std::string_view kind, std::string_view topic) const;
  bool may_subscribe(std::string_view kind, std::string_view topic) const;
  // The kinds that may write `topic`, comma separated, for messages.
  std::string publishers_of(std::string_view topic) const;

 private:
  std::vector<Grant> grants_;
};

std::string_view embedded_table_text();  // generated from deploy/security/access.table

// What a uavloc participant declares in its USER_DATA QoS (copied onto each of its writers, so a
// reader learns a sample's writer from the matched publication): "uavloc kind=K id=I".
struct Identity {
  std::string kind;
  std::string service_id;
};
std::string encode(const Identity& id);
std::optional<Identity> decode(std::string_view user_data);

}  // namespace uavloc::access
