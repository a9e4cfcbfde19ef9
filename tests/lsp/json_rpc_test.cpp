// LSP's framing, and a server that reads on past what is not a message.
#include "lsp/json_rpc.hpp"
#include "lsp/server.hpp"

#include <gtest/gtest.h>

#include <sstream>

using nlohmann::json;
using terminus::lsp::read_message;
using terminus::lsp::write_message;

namespace {

TEST(JsonRpc, WritesAndReadsAFrame) {
  std::stringstream s;
  write_message(s, {{"jsonrpc", "2.0"}, {"id", 1}, {"method", "x"}, {"params", {{"text", "é = 1"}}}});
  const std::string frame = s.str();
  const std::string body = json{{"id", 1}, {"jsonrpc", "2.0"}, {"method", "x"}, {"params", {{"text", "é = 1"}}}}.dump();
  // The length counts bytes (é is two), and the header ends with CRLF CRLF (LSP 3.17, "Header Part").
  EXPECT_EQ(frame, "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body);
  EXPECT_EQ(body.size(), 64u);  // counted by hand: 63 characters, é is two bytes
  auto m = read_message(s);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["params"]["text"], "é = 1");
  EXPECT_FALSE(read_message(s));  // the end of the input
}

TEST(JsonRpc, ReadsOtherHeadersAndRefusesAFrameWithoutLength) {
  std::stringstream s("Content-Type: application/vscode-jsonrpc; charset=utf-8\r\nContent-Length: 2\r\n\r\n{}"
                      "Content-Type: x\r\n\r\n{}");
  auto m = read_message(s);
  ASSERT_TRUE(m);
  EXPECT_EQ(*m, json::object());
  EXPECT_THROW(read_message(s), terminus::lsp::FramingError);
}

TEST(JsonRpc, TheServerAnswersWhatIsNotAMessageAndReadsOn) {
  std::stringstream in, out;
  in << "Content-Length: 5\r\n\r\n{oops";  // not JSON
  write_message(in, json::array({1, 2}));    // not an object
  write_message(in, {{"jsonrpc", "2.0"}, {"id", 7}, {"result", nullptr}});  // a response to nothing
  write_message(in, {{"jsonrpc", "2.0"}, {"id", 8}, {"method", "initialize"}, {"params", json::object()}});
  write_message(in, {{"jsonrpc", "2.0"}, {"id", 9}, {"method", "shutdown"}});
  write_message(in, {{"jsonrpc", "2.0"}, {"method", "exit"}});
  EXPECT_EQ(terminus::lsp::serve(in, out), 0);
  std::vector<json> answers;
  while (auto m = read_message(out)) answers.push_back(*m);
  ASSERT_EQ(answers.size(), 4u);
  EXPECT_EQ(answers[0]["error"]["code"], -32700);  // parse error
  EXPECT_EQ(answers[1]["error"]["code"], -32600);  // invalid request
  EXPECT_EQ(answers[2]["id"], 8);
  EXPECT_TRUE(answers[2]["result"]["capabilities"]["hoverProvider"].get<bool>());
  EXPECT_EQ(answers[3]["id"], 9);
}

TEST(JsonRpc, AClientThatGoesAwayEndsTheServerWithOne) {
  std::stringstream in("Content-Length: 100\r\n\r\n{\"jsonrpc\""), out;
  EXPECT_EQ(terminus::lsp::serve(in, out), 1);
}

}  // namespace
