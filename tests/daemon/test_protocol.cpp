// The operator protocol: framing, the command table, typed requests, state rules. Bad lines
// get an error with its code, never a crash, and nothing is half-accepted.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>
#include <type_traits>

#include "daemon/lib/line_framer.hpp"
#include "daemon/protocol/event_types.hpp"
#include "daemon/protocol/parse_request.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/protocol/reply_types.hpp"
#include "daemon/protocol/utf8.hpp"
#include "daemon/protocol/wire_reference.hpp"

namespace shake::protocol::protocol_test {
namespace {

using daemon::FramedLine;
using daemon::LineFramer;
using protocol::is_valid_utf8;

Error error_of(std::string_view line) {
  const auto parsed = parse_request(line);
  const auto* e = std::get_if<Error>(&parsed.result);
  EXPECT_NE(e, nullptr) << "expected an error for " << line;
  return e ? *e : Error{};
}

std::string code_of(std::string_view line) {
  return error_code_name(error_of(line).code);
}

ParsedRequest request_of(std::string_view line) {
  auto parsed = parse_request(line);
  const auto* r = std::get_if<ParsedRequest>(&parsed.result);
  EXPECT_NE(r, nullptr) << line << ": " << (r ? "" : std::get<Error>(parsed.result).message);
  return r ? *r : ParsedRequest{};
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

TEST(Protocol, ParsesATypedRequestAndKeepsItsId) {
  const ParsedRequest r = request_of(R"({"id": 7, "cmd": "hydraulics", "state": "on"})");
  EXPECT_EQ(r.id, 7);
  ASSERT_EQ(command_of(r.request), Command::Hydraulics);
  EXPECT_TRUE(std::get<HydraulicsRequest>(r.request).on);
  EXPECT_TRUE(r.spec->moves_table);
  const ParsedRequest c = request_of(
      R"({"cmd": "campaign", "reference": "/r.csv", "iterations": 3, "out": "/c", "method": "traditional", "gain": 0.5})");
  const auto& campaign = std::get<CampaignRequest>(c.request);
  EXPECT_EQ(campaign.iterations, 3);
  EXPECT_EQ(campaign.method, IterationMethod::Traditional);
  EXPECT_EQ(campaign.gain, 0.5);
  EXPECT_FALSE(campaign.identify);
}

TEST(Protocol, EveryKindOfBadRequestHasItsCode) {
  EXPECT_EQ(code_of("{not json"), "malformed_json");
  EXPECT_EQ(code_of("[1,2]"), "not_an_object");
  EXPECT_EQ(code_of(R"({"id":1})"), "missing_field");
  EXPECT_EQ(code_of(R"({"id":1,"cmd":5})"), "missing_field");
  const auto unknown = error_of(R"({"id":1,"cmd":"stauts"})");
  EXPECT_EQ(unknown.code, ErrorCode::UnknownCommand);
  EXPECT_NE(unknown.message.find("did you mean 'status'?"), std::string::npos) << unknown.message;
  EXPECT_EQ(code_of(R"({"id":1,"cmd":"hydraulics"})"), "missing_field");
  EXPECT_EQ(code_of(R"({"id":1,"cmd":"hydraulics","state":1})"), "bad_field");
  EXPECT_EQ(code_of(R"({"id":1,"cmd":"hydraulics","state":"maybe"})"), "bad_field");
  EXPECT_EQ(code_of(R"({"id":1,"cmd":"iterate","iterations":2.5})"), "bad_field");
  const auto extra = error_of(R"({"id":1,"cmd":"status","verbos":true})");
  EXPECT_EQ(extra.code, ErrorCode::UnknownField);
  EXPECT_EQ(code_of(R"({"cmd":"load-frf","path":""})"), "bad_value");
}

TEST(Protocol, AKeyGivenTwiceIsRefusedAtAnyDepth) {
  // nlohmann keeps the last value: the second "cmd" would have run.
  const Error top = error_of(R"({"cmd":"status","cmd":"hydraulics","state":"on"})");
  EXPECT_EQ(error_code_name(top.code), std::string("bad_field"));
  EXPECT_EQ(top.message, "field 'cmd' is given twice in the request; give it once");
  EXPECT_EQ(code_of(R"({"cmd":"set","values":{"kp":1,"kp":2}})"), "bad_field");
  // The same key in two objects is no duplicate.
  EXPECT_NE(code_of(R"({"cmd":"status","x":{"a":1},"y":{"a":1}})"), "bad_field");
}

TEST(Protocol, AMonitorRateHasAFloorBeforeItBecomesADecimation) {
  // The trial's 1e-308 reached a float-to-integer cast (undefined behaviour).
  const Error tiny =
      error_of(R"({"cmd":"monitor","signals":["T1_X1.displacement"],"rate_hz":1e-308})");
  EXPECT_EQ(error_code_name(tiny.code), std::string("bad_value"));
  EXPECT_NE(tiny.message.find("must be in [0.01, 1e+06]"), std::string::npos) << tiny.message;
  request_of(R"({"cmd":"monitor","signals":["T1_X1.displacement"],"rate_hz":0.01})");
}

TEST(Protocol, AnIdThatWouldNotComeBackAsSentIsRefused) {
  // The trial: large integer ids came back as doubles.
  const auto big = parse_request(R"({"id":123456789012345678901234567890,"cmd":"status"})");
  const auto* e = std::get_if<Error>(&big.result);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(error_code_name(e->code), std::string("bad_field"));
  EXPECT_NE(e->message.find("would not come back as sent"), std::string::npos) << e->message;
  EXPECT_TRUE(big.id.is_null()) << "the reply has no id to echo";
  // The largest unsigned and signed 64-bit ids and strings come back exactly.
  for (const char* line :
       {R"({"id":18446744073709551615,"cmd":"status"})",
        R"({"id":-9223372036854775808,"cmd":"status"})", R"({"id":"run-7","cmd":"status"})"}) {
    const auto p = parse_request(line);
    ASSERT_NE(std::get_if<ParsedRequest>(&p.result), nullptr) << line;
    const std::string reply = reply_error(p.id, Error{ErrorCode::Busy, "x"});
    EXPECT_NE(reply.find("\"id\":" + nlohmann::json::parse(line)["id"].dump()), std::string::npos)
        << line << " -> " << reply;
  }
}

TEST(Protocol, PathsMustBeAbsoluteAndWithoutNul) {
  const Error rel = error_of(R"({"cmd":"load-frf","path":"frf.csv"})");
  EXPECT_EQ(error_code_name(rel.code), std::string("bad_value"));
  EXPECT_NE(rel.message.find("must be an absolute path"), std::string::npos) << rel.message;
  const Error nul = error_of(R"({"cmd":"load-frf","path":"/tmp/a\u0000b"})");
  EXPECT_NE(nul.message.find("must not contain a NUL"), std::string::npos) << nul.message;
  request_of(R"({"cmd":"load-frf","path":"/tmp/frf.csv"})");
}

TEST(Protocol, NumbersAreRangeCheckedBeforeTheyAreNarrowed) {
  // Regression: 4294967297 was narrowed to int first and iterated once.
  const auto wrapped = error_of(R"({"cmd":"iterate","iterations":4294967297})");
  EXPECT_EQ(wrapped.code, ErrorCode::BadValue);
  EXPECT_NE(wrapped.message.find("[0, 1000]"), std::string::npos) << wrapped.message;
  EXPECT_EQ(code_of(R"({"cmd":"iterate","iterations":-1})"), "bad_value");
  EXPECT_EQ(code_of(R"({"cmd":"iterate","iterations":18446744073709551615})"), "bad_value");
  EXPECT_EQ(code_of(R"({"cmd":"iterate","iterations":2,"gain":0})"), "bad_value");
  EXPECT_EQ(code_of(R"({"cmd":"iterate","iterations":2,"learning_gain":1.5})"), "bad_value");
  // JSON has no infinity: a number beyond double is refused as the line it is.
  EXPECT_EQ(code_of(R"({"cmd":"monitor","signals":["X1.response"],"rate_hz":1e400})"),
            "malformed_json");
  EXPECT_EQ(code_of(R"({"cmd":"monitor","signals":["X1.response"],"duration_s":-3})"), "bad_value");
  EXPECT_EQ(std::get<IterateRequest>(request_of(R"({"cmd":"iterate","iterations":1000})").request)
                .iterations,
            1000);
}

TEST(Protocol, CombinationsOfFieldsFollowTheTable) {
  EXPECT_EQ(code_of(R"({"cmd":"campaign","out":"/c","iterations":2})"), "missing_field");
  EXPECT_EQ(code_of(R"({"cmd":"campaign","out":"/c","reference":"/r.csv"})"), "missing_field");
  EXPECT_EQ(code_of(R"({"cmd":"campaign","out":"/c","resume":true,"iterations":2})"), "bad_field");
  const auto both = error_of(
      R"({"cmd":"campaign","out":"/c","reference":"/r","iterations":2,"frf":"/f","identify":true})");
  EXPECT_EQ(both.code, ErrorCode::BadField);
  EXPECT_NE(both.message.find("'frf' or 'identify'"), std::string::npos) << both.message;
  // identify: false is not given.
  request_of(
      R"({"cmd":"campaign","out":"/c","reference":"/r","iterations":2,"frf":"/f","identify":false})");
  EXPECT_TRUE(std::get<CampaignRequest>(
                  request_of(R"({"cmd":"campaign","out":"/c","resume":true})").request)
                  .resume);
}

/// A request with every field of `spec` set to a value its type, choices and range accept.
json full_request(const CommandSpec& spec) {
  json j = {{"cmd", spec.name}};
  for (const auto& f : spec.fields) {
    // Skip a field that excludes one already set, or that one already set excludes.
    bool excluded = false;
    for (const char* x : f.excludes) excluded = excluded || j.contains(x);
    for (const auto& g : spec.fields) {
      if (!j.contains(g.name)) continue;
      for (const char* x : g.excludes) excluded = excluded || std::string(x) == f.name;
    }
    if (excluded) continue;
    switch (f.type) {
      case FieldType::String:
        j[f.name] = f.choices.empty() ? std::string("x") : std::string(f.choices.back().value);
        break;
      case FieldType::Path:
        j[f.name] = "/tmp/file";
        break;
      case FieldType::Number:
        j[f.name] = f.range ? (f.range->min + f.range->max) / 2 : 0.25;
        if (f.range && f.range->max > 1e5) j[f.name] = 10.0;
        break;
      case FieldType::Integer:
        j[f.name] = f.range ? static_cast<int>(f.range->max) : 3;
        break;
      case FieldType::Boolean:
        j[f.name] = true;
        break;
      case FieldType::StringList:
        j[f.name] = std::vector<std::string>{"a", "b"};
        break;
    }
  }
  return j;
}

TEST(Protocol, TypedRequestsHoldEveryFieldOfTheTable) {
  // parse -> typed -> to_json gives the request back: no field of the table is lost on the way.
  for (const auto& spec : command_table()) {
    const json sent = full_request(spec);
    const ParsedRequest r = request_of(sent.dump());
    ASSERT_NE(r.spec, nullptr) << spec.name;
    EXPECT_EQ(r.spec->id, spec.id);
    EXPECT_EQ(command_of(r.request), spec.id) << spec.name;
    EXPECT_EQ(to_json(r.request), sent) << spec.name;
  }
}

TEST(Protocol, TheTableIsInCommandOrderAndComplete) {
  const auto table = command_table();
  ASSERT_EQ(table.size(), static_cast<std::size_t>(kCommandCount));
  for (std::size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(table[i].id), i) << table[i].name;
    EXPECT_EQ(find_command(table[i].name), &table[i]);
    for (const auto& f : table[i].fields) {
      for (const char* x : f.excludes) EXPECT_NE(table[i].field(x), nullptr) << f.name << " " << x;
      if (f.required_unless) {
        EXPECT_NE(table[i].field(f.required_unless), nullptr) << f.name;
      }
      if (f.cli_sets) {
        EXPECT_NE(table[i].field(f.cli_sets), nullptr) << f.name;
      }
    }
  }
}

TEST(Protocol, StateRulesNameTheStateAndWhatIsNeeded) {
  for (const char* job : {"identify", "play", "iterate", "campaign", "friction"}) {
    const ParsedRequest r = request_of(full_request(*find_command(job)).dump());
    EXPECT_FALSE(state_refusal(r, DaemonState::Armed)) << job;
    for (auto s : {DaemonState::Idle, DaemonState::Pressurising, DaemonState::Running,
                   DaemonState::Computing, DaemonState::Depressurising, DaemonState::Fault}) {
      const auto why = state_refusal(r, s);
      ASSERT_TRUE(why) << job << " in " << state_name(s);
      EXPECT_EQ(why->code, ErrorCode::WrongState);
      EXPECT_NE(why->message.find(std::string("state ") + state_name(s)), std::string::npos)
          << why->message;
      EXPECT_NE(why->message.find("hydraulics on"), std::string::npos) << why->message;
    }
  }
}

TEST(Protocol, EveryWayToStopWorksInEveryState) {
  const ParsedRequest stop = request_of(R"({"cmd":"stop"})");
  const ParsedRequest abort = request_of(R"({"cmd":"abort"})");
  const ParsedRequest off = request_of(R"({"cmd":"hydraulics","state":"off"})");
  const ParsedRequest on = request_of(R"({"cmd":"hydraulics","state":"on"})");
  for (int i = 0; i < kStateCount; ++i) {
    const auto s = static_cast<DaemonState>(i);
    EXPECT_FALSE(state_refusal(stop, s)) << state_name(s);
    EXPECT_FALSE(state_refusal(abort, s)) << state_name(s);
    EXPECT_FALSE(state_refusal(off, s)) << state_name(s);
  }
  EXPECT_EQ(stop.spec->access, Access::Anyone);
  EXPECT_EQ(abort.spec->access, Access::Anyone);
  // `hydraulics on` narrows the command's states to its own.
  EXPECT_FALSE(state_refusal(on, DaemonState::Idle));
  EXPECT_TRUE(state_refusal(on, DaemonState::Pressurising));
  EXPECT_TRUE(state_refusal(on, DaemonState::Fault));
}

TEST(Protocol, ErrorRepliesCarryTheIdAndTheirFields) {
  const auto parsed = parse_request(R"({"id":"abc","cmd":"nope"})");
  EXPECT_EQ(parsed.id, "abc");
  const json reply = json::parse(reply_error(parsed.id, {ErrorCode::CampaignDiverged, "x"},
                                             CampaignReply{.result = "diverged", .out = "/c"}));
  EXPECT_EQ(reply["id"], "abc");
  EXPECT_EQ(reply["ok"], false);
  EXPECT_EQ(reply["error"]["code"], "campaign_diverged");
  EXPECT_EQ(reply["out"], "/c");
}

TEST(Protocol, RepliesAreSingleLines) {
  const std::string ok = reply_ok(1, SetReply{.path = "two\nlines"});
  EXPECT_EQ(ok.find('\n'), ok.size() - 1);
  EXPECT_EQ(json::parse(ok)["ok"], true);
}

std::string protocol_md() {
  std::ifstream in(std::string(SHAKE_SOURCE_DIR) + "/docs/protocol.md");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// What docs/protocol.md has between `begin` and `end` (or a note that it has no such part).
std::string between(const std::string& doc, const std::string& begin, const std::string& end) {
  const auto b = doc.find(begin);
  const auto e = doc.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) return "(no markers)";
  return doc.substr(b + begin.size(), e - b - begin.size());
}

TEST(Protocol, TheProtocolDocsTableIsTheCommandTable) {
  EXPECT_EQ(
      between(protocol_md(), "<!-- protocol-table: generated by `shakectl protocol-table` -->\n",
              "<!-- protocol-table end -->"),
      markdown_table())
      << "docs/protocol.md's protocol table differs from the command table: paste the output of "
         "`build/daemon/shakectl protocol-table` between the markers";
}

TEST(Protocol, TheRepliesReferenceIsTheReplyAndEventTypes) {
  EXPECT_EQ(between(protocol_md(),
                    "<!-- protocol-replies: generated by `shakectl protocol-table --replies` -->\n",
                    "<!-- protocol-replies end -->"),
            markdown_wire_reference())
      << "docs/protocol.md's replies and events differ from their types: paste the output of "
         "`build/daemon/shakectl protocol-table --replies` between the markers";
}

/// Every field name a type of `Types` has.
template <class... Types>
void add_names(std::set<std::string>& names, std::type_identity<std::tuple<Types...>>) {
  const auto add = [&]<class T>(std::type_identity<T>) {
    std::apply([&](const auto&... f) { (names.insert(f.name), ...); }, T::fields());
  };
  (add(std::type_identity<Types>()), ...);
}

TEST(Protocol, TheCommandTablesReplyTextNamesOnlyFieldsTheTypesHave) {
  // The reply column is prose: the keys it quotes ({"path", "value"}, "event": ...) must be
  // fields of the command's reply type or of an event, so that a field renamed in the types
  // cannot leave the text behind.
  const std::regex key(R"re((?:\{|, )"([a-z_0-9]+)")re");
  for (const auto& c : command_table()) {
    std::set<std::string> names{"event", "id", "ok", "error"};
    add_names(names, std::type_identity<EventTypes>());
    add_names(names,
              std::type_identity<std::tuple<CampaignLevel, FaultDetail, FrictionActuator>>());
    const auto add_reply = [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((I == static_cast<std::size_t>(c.id)
            ? add_names(names,
                        std::type_identity<std::tuple<std::tuple_element_t<I, ReplyTypes>>>())
            : void()),
       ...);
    };
    add_reply(std::make_index_sequence<kCommandCount>());
    const std::string text = c.reply;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), key);
         it != std::sregex_iterator(); ++it) {
      EXPECT_TRUE(names.count((*it)[1])) << c.name << "'s reply text names '" << (*it)[1]
                                         << "', a field its reply and the events do not have";
    }
  }
}

}  // namespace
}  // namespace shake::protocol::protocol_test
