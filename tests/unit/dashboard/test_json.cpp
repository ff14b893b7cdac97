// JSON emitter and report: escaping, non-finite numbers, structure, golden file, atomic write.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "fixture.hpp"
#include "uavloc/dashboard/json.hpp"

namespace uavloc::dashboard {
namespace {

// A strict RFC 8259 recogniser (no extensions: no NaN, no trailing commas, no bare control
// characters or invalid UTF-8 in strings), independent of the writer under test.
class JsonChecker {
 public:
  explicit JsonChecker(std::string_view t) : t_(t) {}
  bool valid() {
    ws();
    if (!value()) return false;
    ws();
    return i_ == t_.size();
  }

 private:
  bool value() {
    if (i_ >= t_.size()) return false;
    switch (t_[i_]) {
      case '{': return object();
      case '[': return array();
      case '"': return string();
      case 't': return lit("true");
      case 'f': return lit("false");
      case 'n': return lit("null");
      default: return number();
    }
  }
  bool object() {
    ++i_;
    ws();
    if (peek('}')) return ++i_, true;
    for (;;) {
      ws();
      if (!peek('"') || !string()) return false;
      ws();
      if (!peek(':')) return false;
      ++i_;
      ws();
      if (!value()) return false;
      ws();
      if (peek('}')) return ++i_, true;
      if (!peek(',')) return false;
      ++i_;
    }
  }
  bool array() {
    ++i_;
    ws();
    if (peek(']')) return ++i_, true;
    for (;;) {
      ws();
      if (!value()) return false;
      ws();
      if (peek(']')) return ++i_, true;
      if (!peek(',')) return false;
      ++i_;
    }
  }
  bool string() {
    ++i_;
    while (i_ < t_.size()) {
      const auto c = static_cast<unsigned char>(t_[i_]);
      if (c == '"') return ++i_, true;
      if (c < 0x20) return false;
      if (c == '\\') {
        if (++i_ >= t_.size()) return false;
        const char e = t_[i_];
        if (e == 'u') {
          for (int k = 1; k <= 4; ++k) {
            if (i_ + k >= t_.size()) return false;
            if (!std::isxdigit(static_cast<unsigned char>(t_[i_ + k]))) return false;
          }
          i_ += 5;
          continue;
        }
        if (std::string_view("\"\\/bfnrt").find(e) == std::string_view::npos) return false;
        ++i_;
        continue;
      }
      if (c >= 0x80) {  // UTF-8: lead byte then continuation bytes (structure only)
        const size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
        if (n == 0 || c > 0xF4 || i_ + n > t_.size()) return false;
        for (size_t k = 1; k < n; ++k) {
          if ((static_cast<unsigned char>(t_[i_ + k]) & 0xC0) != 0x80) return false;
        }
        i_ += n;
        continue;
      }
      ++i_;
    }
    return false;
  }
  bool number() {
    const size_t start = i_;
    if (peek('-')) ++i_;
    if (peek('0')) {
      ++i_;
    } else if (!digits()) {
      return false;
    }
    if (peek('.')) {
      ++i_;
      if (!digits()) return false;
    }
    if (peek('e') || peek('E')) {
      ++i_;
      if (peek('+') || peek('-')) ++i_;
      if (!digits()) return false;
    }
    return i_ > start;
  }
  bool digits() {
    const size_t s = i_;
    while (i_ < t_.size() && std::isdigit(static_cast<unsigned char>(t_[i_]))) ++i_;
    return i_ > s;
  }
  bool lit(std::string_view w) {
    if (t_.substr(i_, w.size()) != w) return false;
    i_ += w.size();
    return true;
  }
  bool peek(char c) const { return i_ < t_.size() && t_[i_] == c; }
  void ws() {
    while (i_ < t_.size() && std::string_view(" \t\n\r").find(t_[i_]) != std::string_view::npos) {
      ++i_;
    }
  }
  std::string_view t_;
  size_t i_ = 0;
};

bool valid_json(std::string_view t) { return JsonChecker(t).valid(); }

TEST(JsonChecker, RejectsWhatJsonForbids) {
  // The checker itself must be able to fail, or the structural tests below prove nothing.
  EXPECT_TRUE(valid_json(R"({"a": [1, -2.5e3, true, null, "x\n"]})"));
  EXPECT_FALSE(valid_json(R"({"a": NaN})"));
  EXPECT_FALSE(valid_json(R"({"a": 1,})"));
  EXPECT_FALSE(valid_json("\"tab\there\""));
  EXPECT_FALSE(valid_json("\"\xff\""));
  EXPECT_FALSE(valid_json(R"("\x")"));
  EXPECT_FALSE(valid_json("01"));
}

TEST(JsonQuote, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(json_quote("plain"), "\"plain\"");
  EXPECT_EQ(json_quote("say \"hi\""), R"("say \"hi\"")");
  EXPECT_EQ(json_quote("C:\\dir"), R"("C:\\dir")");
  EXPECT_EQ(json_quote("a\nb\tc\rd\be\ff"), R"("a\nb\tc\rd\be\ff")");
  EXPECT_EQ(json_quote(std::string("\x01\x1f\0", 3)), R"("\u0001\u001f\u0000")");
  EXPECT_EQ(json_quote("/ and \x7f stay"), "\"/ and \x7f stay\"");
  EXPECT_EQ(json_quote(""), "\"\"");
}

TEST(JsonQuote, KeepsValidUtf8AndReplacesInvalidBytes) {
  const std::string utf8 = "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9b\xb8";  // 2-, 3- and 4-byte forms
  EXPECT_EQ(json_quote(utf8), "\"" + utf8 + "\"");
  EXPECT_EQ(json_quote("a\xff" "b"), R"("a\ufffdb")");
  EXPECT_EQ(json_quote("\xc0\xaf"), R"("\ufffd\ufffd")");          // overlong '/'
  EXPECT_EQ(json_quote("\xed\xa0\x80"), R"("\ufffd\ufffd\ufffd")");  // UTF-16 surrogate
  EXPECT_EQ(json_quote("\xe2\x82"), R"("\ufffd\ufffd")");          // truncated sequence
  EXPECT_EQ(json_quote("\xf4\x90\x80\x80"), R"("\ufffd\ufffd\ufffd\ufffd")");  // > U+10FFFF
}

TEST(JsonQuote, AnyBytesGiveValidJson) {
  std::mt19937 rng(12345);
  for (int round = 0; round < 2000; ++round) {
    std::string s(rng() % 24, '\0');
    for (char& c : s) c = static_cast<char>(rng() % 256);
    const std::string q = json_quote(s);
    ASSERT_TRUE(valid_json(q)) << q;
  }
}

TEST(JsonNumber, NonFiniteIsNullAndFiniteRoundTrips) {
  EXPECT_EQ(json_number(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(json_number(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(json_number(-std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(json_number(0.1), "0.1");
  EXPECT_EQ(json_number(30), "30");
  EXPECT_EQ(json_number(-26.125), "-26.125");
  for (double v : {1e300, -1e-300, 2.0 / 3.0, 123456789.123456789, 5e-324}) {
    const std::string t = json_number(v);
    EXPECT_TRUE(valid_json(t)) << t;
    EXPECT_EQ(std::strtod(t.c_str(), nullptr), v) << t;
  }
}

TEST(JsonWriter, PrettyPrintsWithTwoSpaces) {
  JsonWriter w;
  w.begin_object();
  w.key("a").value(1);
  w.key("b").begin_array().value("x").value(kNaN).value(true).end_array();
  w.key("c").begin_object().end_object();
  w.key("d").begin_array().end_array();
  w.key("e").value(static_cast<int64_t>(-1'700'000'000'000'000'001));
  w.key("f").value(std::numeric_limits<uint64_t>::max());
  w.end_object();
  EXPECT_EQ(w.str(),
            "{\n"
            "  \"a\": 1,\n"
            "  \"b\": [\n"
            "    \"x\",\n"
            "    null,\n"
            "    true\n"
            "  ],\n"
            "  \"c\": {},\n"
            "  \"d\": [],\n"
            "  \"e\": -1700000000000000001,\n"
            "  \"f\": 18446744073709551615\n"
            "}\n");
}

TEST(JsonWriter, RejectsMisuse) {
  {
    JsonWriter w;
    w.begin_object();
    EXPECT_THROW(w.value(1), std::logic_error);  // value without key
    EXPECT_THROW(w.end_array(), std::logic_error);
    EXPECT_THROW(w.str(), std::logic_error);  // incomplete
  }
  {
    JsonWriter w;
    w.begin_array();
    EXPECT_THROW(w.key("k"), std::logic_error);
  }
  {
    JsonWriter w;
    w.value(1);
    EXPECT_THROW(w.value(2), std::logic_error);  // after the end
  }
  {
    JsonWriter w;
    w.begin_object().key("k");
    EXPECT_THROW(w.end_object(), std::logic_error);  // key without value
  }
}

TEST(Report, GoldenFile) {
  const std::string json = report_json(test::finalized(test::fixed_snapshot()), {"lsq"});
  EXPECT_TRUE(valid_json(json));
  test::expect_golden(json, "report.json");
}

TEST(Report, CarriesTheSchemaAndNullsForUnknowns) {
  const std::string json = report_json(test::finalized(test::fixed_snapshot()), {"lsq"});
  for (const char* needle :
       {"\"mission\": {", "\"gds\": [", "\"summary\": {", "\"drones\": [", "\"services\": [",
        "\"truth\": {", "\"estimates\": {", "\"counters\": {", "\"complete\": false",
        "\"all_localized\": false", "\"stamp_ns\": 1700000123400000000", "\"bound_m\": null",
        "\"p95_error_m\": 5", "\"median_error_m\": 1.25", "\"error_m\": 0.625",
        "\"reason\": \"singular geometry: \\\"collinear\\\"\\nwaypoints\"",
        "\"last_error\": \"tty\\u0001 closed \\ufffd\""}) {
    EXPECT_NE(json.find(needle), std::string::npos) << needle;
  }
  EXPECT_EQ(json.find("nan"), std::string::npos);
  EXPECT_EQ(json.find("inf"), std::string::npos);
  // GD order in the report is the natural one.
  EXPECT_LT(json.find("\"GD3\""), json.find("\"GD10\""));
}

TEST(Report, EmptySnapshotIsValid) {
  Snapshot s;
  const std::string json = report_json(s, {"lsq"});
  EXPECT_TRUE(valid_json(json)) << json;
  EXPECT_NE(json.find("\"phase\": \"unknown\""), std::string::npos);
  EXPECT_NE(json.find("\"gds\": []"), std::string::npos);
  EXPECT_NE(json.find("\"summary\": {}"), std::string::npos);
}

TEST(Report, HostileStringsStillGiveValidJson) {
  Snapshot s = test::fixed_snapshot();
  std::mt19937 rng(7);
  auto junk = [&] {
    std::string t(1 + rng() % 40, '\0');
    for (char& c : t) c = static_cast<char>(rng() % 256);
    return t;
  };
  s.mission.mission_id = junk();
  s.gds[0].gd_id = junk();
  s.gds[0].estimates[junk()] = test::estimate(1, 2, 3, 4, EstimateStatus::kFinal, junk());
  s.services[0].counters[junk()] = 99;
  s.services[0].last_error = junk();
  s.drones[0].drone_id = junk();
  s.drones[0].x_m = std::numeric_limits<double>::infinity();
  finalize(s);
  const std::string json = report_json(s, {junk()});
  EXPECT_TRUE(valid_json(json));
}

class AtomicWrite : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("uavloc-dashboard-test-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  static std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::filesystem::path dir_;
};

TEST_F(AtomicWrite, WritesAndReplacesWithoutLeavingTheTemporary) {
  const auto path = (dir_ / "report.json").string();
  write_file_atomic(path, "first\n");
  EXPECT_EQ(slurp(path), "first\n");
  write_file_atomic(path, "second, longer\n");
  EXPECT_EQ(slurp(path), "second, longer\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST_F(AtomicWrite, FailureNamesTheFile) {
  const auto path = (dir_ / "no-such-dir" / "report.json").string();
  try {
    write_file_atomic(path, "x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ".tmp"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uavloc::dashboard
