// The operator protocol's framing and validation: bad lines get an error, never a crash.
#include <gtest/gtest.h>

#include "daemon/lib/line_framer.hpp"
#include "daemon/lib/protocol.hpp"

namespace shake::daemon {
namespace {

ProtocolError error_of(std::string_view line) {
  const auto parsed = parse_request(line);
  const auto* e = std::get_if<ProtocolError>(&parsed.result);
  EXPECT_NE(e, nullptr) << "expected an error for " << line;
  return e ? *e : ProtocolError{};
}

TEST(LineFramer, SplitsLinesAcrossChunksAndStripsCarriageReturns) {
  LineFramer framer;
  std::vector<FramedLine> lines;
  framer.feed("{\"a\":1}\r\n{\"b\"", lines);
  framer.feed(":2}\n\n", lines);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].text, "{\"a\":1}");
  EXPECT_EQ(lines[1].text, "{\"b\":2}");
  EXPECT_EQ(lines[2].text, "");
}

TEST(LineFramer, DropsAnOversizedLineOnceAndRecovers) {
  LineFramer framer(16);
  std::vector<FramedLine> lines;
  framer.feed(std::string(10, 'x'), lines);
  framer.feed(std::string(10, 'y'), lines);  // now over 16 without a newline
  framer.feed(std::string(100, 'z') + "\nok\n", lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(lines[0].oversized);
  EXPECT_FALSE(lines[1].oversized);
  EXPECT_EQ(lines[1].text, "ok");
}

TEST(Utf8, AcceptsValidAndRejectsInvalid) {
  EXPECT_TRUE(is_valid_utf8("plain ascii"));
  EXPECT_TRUE(is_valid_utf8("\xc3\xa9t\xc3\xa9 \xe2\x82\xac \xf0\x9f\x8c\x8d"));
  EXPECT_FALSE(is_valid_utf8("\xff"));
  EXPECT_FALSE(is_valid_utf8("\xc3"));              // truncated
  EXPECT_FALSE(is_valid_utf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(is_valid_utf8("\xed\xa0\x80"));      // surrogate
  EXPECT_FALSE(is_valid_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
}

TEST(Protocol, ParsesAValidRequestAndKeepsItsId) {
  const auto parsed = parse_request(R"({"id": 7, "cmd": "hydraulics", "state": "on"})");
  const auto* r = std::get_if<Request>(&parsed.result);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->id, 7);
  EXPECT_EQ(r->cmd, "hydraulics");
  EXPECT_TRUE(r->spec->moves_table);
}

TEST(Protocol, EveryKindOfBadRequestHasItsCode) {
  EXPECT_EQ(error_of("{not json").code, "malformed_json");
  EXPECT_EQ(error_of("[1,2]").code, "not_an_object");
  EXPECT_EQ(error_of(R"({"id":1})").code, "missing_field");
  EXPECT_EQ(error_of(R"({"id":1,"cmd":5})").code, "missing_field");
  const auto unknown = error_of(R"({"id":1,"cmd":"stauts"})");
  EXPECT_EQ(unknown.code, "unknown_command");
  EXPECT_NE(unknown.message.find("did you mean 'status'?"), std::string::npos) << unknown.message;
  EXPECT_EQ(error_of(R"({"id":1,"cmd":"hydraulics"})").code, "missing_field");
  EXPECT_EQ(error_of(R"({"id":1,"cmd":"hydraulics","state":1})").code, "bad_field");
  EXPECT_EQ(error_of(R"({"id":1,"cmd":"hydraulics","state":"maybe"})").code, "bad_field");
  EXPECT_EQ(error_of(R"({"id":1,"cmd":"iterate","iterations":2.5})").code, "bad_field");
  const auto extra = error_of(R"({"id":1,"cmd":"status","verbos":true})");
  EXPECT_EQ(extra.code, "unknown_field");
}

TEST(Protocol, ErrorRepliesCarryTheIdEvenForBadFields) {
  const auto parsed = parse_request(R"({"id":"abc","cmd":"nope"})");
  EXPECT_EQ(parsed.id, "abc");
  const json reply = json::parse(reply_error(parsed.id, "unknown_command", "x"));
  EXPECT_EQ(reply["id"], "abc");
  EXPECT_EQ(reply["ok"], false);
  EXPECT_EQ(reply["error"]["code"], "unknown_command");
}

TEST(Protocol, RepliesAreSingleLines) {
  const std::string ok = reply_ok(1, json{{"text", "two\nlines"}});
  EXPECT_EQ(ok.find('\n'), ok.size() - 1);
  EXPECT_EQ(json::parse(ok)["ok"], true);
}

}  // namespace
}  // namespace shake::daemon
