#include "uavloc/localization/shard.hpp"

#include <charconv>

namespace uavloc::localization {

uint64_t stable_hash(std::string_view s) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

bool Shard::owns(std::string_view gd_id) const {
  return count <= 1 || stable_hash(gd_id) % count == index;
}

std::optional<Shard> parse_shard(std::string_view text, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<Shard> {
    if (error) *error = "--shard '" + std::string(text) + "': " + why;
    return std::nullopt;
  };
  const auto slash = text.find('/');
  if (slash == std::string_view::npos) return fail("expected k/N, e.g. 0/2");
  Shard s;
  const auto a = text.substr(0, slash), b = text.substr(slash + 1);
  if (a.empty() || std::from_chars(a.data(), a.data() + a.size(), s.index).ptr != a.data() + a.size())
    return fail("k is not a non-negative integer");
  if (b.empty() || std::from_chars(b.data(), b.data() + b.size(), s.count).ptr != b.data() + b.size())
    return fail("N is not a positive integer");
  if (s.count == 0) return fail("N must be at least 1");
  if (s.index >= s.count) return fail("k must be in 0..N-1");
  return s;
}

}  // namespace uavloc::localization
