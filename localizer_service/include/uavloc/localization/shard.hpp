#pragma once
// Scale-out: `--shard k/N` runs N localizers side by side, each owning the GDs whose stable hash
// (FNV-1a 64 of the id, the same on every machine and build) is k modulo N. The shards together
// cover every GD exactly once.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace uavloc::localization {

struct Shard {
  uint32_t index = 0;  // k, 0 <= k < count
  uint32_t count = 1;  // N
  bool owns(std::string_view gd_id) const;
};

uint64_t stable_hash(std::string_view s);  // FNV-1a, 64 bit

// Parses "k/N" (0 <= k < N); nullopt with *error naming the problem otherwise.
std::optional<Shard> parse_shard(std::string_view text, std::string* error);

}  // namespace uavloc::localization
