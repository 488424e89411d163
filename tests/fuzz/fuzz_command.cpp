// The command socket's parser (firmware::command::parse_request, one JSON line) fed arbitrary
// bytes: it reads a request or names an error from the protocol's table, never throws or
// crashes, and what it accepts can be answered.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "firmware/command/protocol.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  firmware::command::Request r;
  firmware::command::RequestError e;
  if (firmware::command::parse_request(line, r, e)) {
    ivpf::fuzz::check(e.code.empty(), "an accepted request has no error");
    ivpf::fuzz::check(r.goals.size() <= 32, "at most the queue's goals");
    const std::string reply = firmware::command::ok_reply(r);
    ivpf::fuzz::check(!reply.empty() && reply.back() == '\n', "a reply is one line");
  } else {
    ivpf::fuzz::check(!e.code.empty(), "a refused request names its error");
    const std::string reply = firmware::command::error_reply(e.has_req, e.req, e.code, e.message);
    ivpf::fuzz::check(reply.find('\n') == reply.size() - 1, "an error reply is one line");
  }
  return 0;
}
