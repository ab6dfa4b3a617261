// What every luxposectl command shares: the global options, the action the parsed command
// line runs, and the printing of answers (Emit) and errors all commands use.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

#include "client/answer_json.h"
#include "client/client.h"
#include "common/status.h"

namespace luxpose::cli {

// What the chosen command does once the command line is parsed, given the client.
using Action = std::function<int(Client&)>;

// The options every command takes (they may come before or after the command), and the
// action of the command given.
struct Globals {
  std::string server = "127.0.0.1:50051";
  std::string token;
  std::string tls_ca, tls_cert, tls_key;  // paths
  std::string tls_server_name;
  bool json = false;
  int timeout_ms = 30'000;

  Action action;
};

// A server message in this program's terms: the request fields it names
// (allow_extrapolation, skip_invalid, ...) as the flags that set them.
std::string InCliTerms(std::string message);

// A server's refusal of one measurement, short enough for a row of a table: without a
// "marker N: " prefix, up to its details (the first ": "), at most 160 characters, in
// CLI terms.
std::string ShortRefusal(std::string message);
// With `on` (--json), Fail also prints the error as one JSON document on stdout:
// {"error": ErrorJson}.
void ReportErrorsAsJson(bool on);
// The server the command talks to, for Fail's hint when it cannot be reached.
void ReportServerAddress(const std::string& address);
// An error as JSON: code (name), code_number, message, reason (the ErrorInfo's, else the
// code's name) and metadata.
nlohmann::json ErrorJson(const Status& s);

// Prints "error: CODE: message" on stderr, in CLI terms; returns the exit code of a
// failed command (1).
int Fail(const Status& s);

// Prints one JSON document on stdout, indented by 2.
void PrintJson(const nlohmann::json& j);

// The one place a command prints its answer: with --json, ToJson(answer) with `extra`
// (fields only the CLI knows, such as the camera id it asked about) merged in; else
// `text`, called with the answer (or with nothing). Returns 0, a printed answer's exit
// code. `answer` is a message or a document the command made.
template <typename Answer, typename Text>
int Emit(const Globals& g, const Answer& answer, const nlohmann::json& extra,
         Text&& text) {
  if (!g.json) {
    if constexpr (std::is_invocable_v<Text, const Answer&>) {
      text(answer);
    } else {
      text();
    }
    return 0;
  }
  nlohmann::json j = ToJson(answer);
  if (!extra.empty()) MergeJson(j, extra);
  PrintJson(j);
  return 0;
}
template <typename Answer, typename Text>
int Emit(const Globals& g, const Answer& answer, Text&& text) {
  return Emit(g, answer, nlohmann::json::object(), std::forward<Text>(text));
}
// A call's answer, or its error (Fail).
template <typename Answer, typename Text>
int Emit(const Globals& g, const Result<Answer>& r, Text&& text) {
  if (!r.ok()) return Fail(r.status());
  return Emit(g, *r, std::forward<Text>(text));
}

// The client's options, with the TLS files read (a file that cannot be read ends the
// program).
ClientOptions ClientOptionsOf(const Globals& g);

// --since: seconds since the Unix epoch, or a UTC date YYYY-MM-DD[THH:MM[:SS]][Z];
// empty: 0.
Result<int64_t> ParseSince(const std::string& text);

// The help of every --since option.
inline constexpr const char* kSinceHelp =
    "only verifications measured since: Unix seconds or a UTC date (2026-12-17, "
    "2026-12-17T08:30:00Z)";

// Adds --json to `cmd`, and makes `run` the program's action when `cmd` is given.
void OnParsed(CLI::App* cmd, Globals& g, Action run);

}  // namespace luxpose::cli
