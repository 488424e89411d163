// The command protocol's parser (firmware/command/protocol.hpp, docs/operate.md): each command
// read with its fields, and every kind of bad line refused with its code from the table.
#include <string>

#include "firmware/command/protocol.hpp"

#include <CppUTest/TestHarness.h>

using firmware::command::CommandKind;
using firmware::command::Request;
using firmware::command::RequestError;

namespace {

std::string code_of(const std::string& line) {
  Request r;
  RequestError e;
  if (firmware::command::parse_request(line, r, e)) return "ok";
  return e.code;
}

}  // namespace

TEST_GROUP(CommandProtocol){};

TEST(CommandProtocol, GivenAGoto_ThenItsPoseAndFieldsAreRead) {
  Request r;
  RequestError e;
  CHECK(firmware::command::parse_request(
      R"({"v":1,"req":42,"cmd":"goto","position":[0.45,0,0.4],"orientation":[0,1,0,0],"tolerance":0.02,"dwell_s":1.5,"speed_scale":0.5})",
      r, e));
  CHECK(r.kind == CommandKind::kGoto);
  CHECK(r.has_req);
  CHECK_EQUAL(42, r.req);
  CHECK_EQUAL(1U, r.goals.size());
  DOUBLES_EQUAL(0.45, r.goals[0].position.x(), 0.0);
  CHECK(r.goals[0].has_orientation);
  DOUBLES_EQUAL(1.0, r.goals[0].orientation.x(), 0.0);
  DOUBLES_EQUAL(0.02, r.goals[0].tolerance, 0.0);
  DOUBLES_EQUAL(1.5, r.goals[0].dwell_s, 0.0);
  DOUBLES_EQUAL(0.5, r.goals[0].speed_scale, 0.0);
  STRCMP_EQUAL("{\"v\":1,\"req\":42,\"ok\":true,\"cmd\":\"goto\",\"goal\":3}\n",
               firmware::command::ok_reply(r, "\"goal\":3").c_str());
}

TEST(CommandProtocol, GivenQueueStreamSpeedSubscribe_ThenRead) {
  Request r;
  RequestError e;
  CHECK(firmware::command::parse_request(R"({"cmd":"queue","goals":[{"position":[0.4,0,0.3]},{"position":[0.3,0.1,0.3],"dwell_s":0.2}]})", r, e));
  CHECK_EQUAL(2U, r.goals.size());
  DOUBLES_EQUAL(0.2, r.goals[1].dwell_s, 0.0);
  CHECK(firmware::command::parse_request(R"({"cmd":"stream","position":[0.4,0,0.3]})", r, e));
  DOUBLES_EQUAL(firmware::command::kDefaultStreamTimeout, r.value, 0.0);
  CHECK(firmware::command::parse_request(R"({"cmd":"speed","value":0.25})", r, e));
  DOUBLES_EQUAL(0.25, r.value, 0.0);
  CHECK(firmware::command::parse_request(R"({"cmd":"subscribe","telemetry_hz":10})", r, e));
  CHECK(r.events);
  DOUBLES_EQUAL(10.0, r.telemetry_hz, 0.0);
  for (const char* c : {"cancel", "stop", "recover", "status"}) {
    CHECK_EQUAL(std::string("ok"), code_of(std::string(R"({"cmd":")") + c + "\"}"));
  }
}

TEST(CommandProtocol, GivenBadLines_ThenEachIsRefusedWithItsCode) {
  CHECK_EQUAL(std::string("malformed-json"), code_of("{\"cmd\":\"status\""));
  CHECK_EQUAL(std::string("malformed-json"), code_of(""));
  CHECK_EQUAL(std::string("malformed-json"), code_of("\xff\xfe{"));
  CHECK_EQUAL(std::string("not-an-object"), code_of("[1,2,3]"));
  CHECK_EQUAL(std::string("missing-field"), code_of("{}"));
  CHECK_EQUAL(std::string("wrong-type"), code_of(R"({"cmd":7})"));
  CHECK_EQUAL(std::string("unknown-command"), code_of(R"({"cmd":"fly"})"));
  CHECK_EQUAL(std::string("unsupported-version"), code_of(R"({"v":2,"cmd":"status"})"));
  CHECK_EQUAL(std::string("unknown-field"), code_of(R"({"cmd":"status","colour":"red"})"));
  CHECK_EQUAL(std::string("missing-field"), code_of(R"({"cmd":"goto"})"));
  CHECK_EQUAL(std::string("wrong-type"), code_of(R"({"cmd":"goto","position":[0.4,"x",0.3]})"));
  CHECK_EQUAL(std::string("wrong-type"), code_of(R"({"cmd":"goto","position":[0.4,0.3]})"));
  CHECK_EQUAL(std::string("wrong-type"), code_of(R"({"cmd":"goto","position":[0.4,0,0.3],"tolerance":"big"})"));
  CHECK_EQUAL(std::string("bad-value"), code_of(R"({"cmd":"goto","position":[0.4,0,0.3],"speed_scale":0})"));
  CHECK_EQUAL(std::string("bad-value"), code_of(R"({"cmd":"speed","value":1.5})"));
  CHECK_EQUAL(std::string("missing-field"), code_of(R"({"cmd":"speed"})"));
  CHECK_EQUAL(std::string("bad-value"), code_of(R"({"cmd":"stream","position":[0.4,0,0.3],"timeout_s":60})"));
  CHECK_EQUAL(std::string("bad-value"), code_of(R"({"cmd":"subscribe","telemetry_hz":1000})"));
  CHECK_EQUAL(std::string("wrong-type"), code_of(R"({"cmd":"queue","goals":[]})"));
  CHECK_EQUAL(std::string("wrong-type"), code_of(R"({"cmd":"queue","goals":[3]})"));
  CHECK_EQUAL(std::string("unknown-field"), code_of(R"({"cmd":"queue","goals":[{"position":[0.4,0,0.3],"pos":1}]})"));
  std::string many = R"({"cmd":"queue","goals":[)";
  for (int i = 0; i < 33; ++i) many += std::string(i ? "," : "") + R"({"position":[0.4,0,0.3]})";
  CHECK_EQUAL(std::string("too-many-goals"), code_of(many + "]}"));
  CHECK_EQUAL(std::string("line-too-long"), code_of(std::string(5000, ' ')));
  // The request id comes back in the error when it could be read.
  Request r;
  RequestError e;
  CHECK_FALSE(firmware::command::parse_request(R"({"req":9,"cmd":"fly"})", r, e));
  CHECK(e.has_req);
  CHECK_EQUAL(9, e.req);
  const std::string reply = firmware::command::error_reply(e.has_req, e.req, e.code, e.message);
  STRCMP_CONTAINS("\"req\":9", reply.c_str());
  STRCMP_CONTAINS("\"ok\":false", reply.c_str());
  STRCMP_CONTAINS("\"error\":\"unknown-command\"", reply.c_str());
}
