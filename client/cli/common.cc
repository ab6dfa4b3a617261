#include "client/cli/common.h"

#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>

#include "common/text.h"
#include "formats/csv.h"

namespace luxpose::cli {

std::string InCliTerms(std::string message) {
  // The request fields server messages name, as this program's flags. A message that
  // already gives the flag in brackets loses the bracket.
  static const std::pair<const char*, const char*> kFlags[] = {
      {"allow_extrapolation", "--allow-extrapolation"},
      {"skip_invalid", "--skip-invalid"},
      {"drop_first_frames", "--drop-first"},
      {"idempotency_key", "--idempotency-key"},
  };
  for (const auto& [field, flag] : kFlags) {
    const std::string bracketed = std::string(" (") + flag + ")";
    for (size_t at = message.find(bracketed); at != std::string::npos;
         at = message.find(bracketed, at)) {
      message.erase(at, bracketed.size());
    }
    for (size_t at = message.find(field); at != std::string::npos;
         at = message.find(field, at + std::strlen(flag))) {
      message.replace(at, std::strlen(field), flag);
    }
  }
  return message;
}

std::string ShortRefusal(std::string message) {
  if (message.rfind("marker ", 0) == 0) {
    if (size_t skip = message.find(": "); skip != std::string::npos)
      message.erase(0, skip + 2);
  }
  if (size_t cut = message.find(": "); cut != std::string::npos) message.resize(cut);
  if (message.size() > 160) message = message.substr(0, 157) + "...";
  return InCliTerms(message);
}

namespace {

bool json_errors = false;
std::string server_address;

// A metadata value for a reader: a number at 6 significant digits, text as it is.
std::string Readable(const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size()) return value;
  return ShowNumber(v, 6);
}

// "axis z, value 1200, lo 546.97, hi 830.61"
std::string MetadataText(const ErrorInfo& info) {
  std::string out;
  for (const auto& [key, value] : info.metadata)
    out += (out.empty() ? "" : ", ") + key + " " + Readable(value);
  return out;
}

}  // namespace

void ReportErrorsAsJson(bool on) { json_errors = on; }
void ReportServerAddress(const std::string& address) { server_address = address; }

nlohmann::json ErrorJson(const Status& s) {
  nlohmann::json metadata = nlohmann::json::object();
  if (const ErrorInfo* info = s.info())
    for (const auto& [key, value] : info->metadata) metadata[key] = value;
  return {{"code", CodeName(s.code())},
          {"code_number", static_cast<int>(s.code())},
          {"message", InCliTerms(s.message())},
          {"reason", s.reason()},
          {"metadata", metadata}};
}

int Fail(const Status& s) {
  std::cerr << "error: " << InCliTerms(s.ToString()) << "\n";
  // A reason that only repeats the code says nothing more.
  if (const ErrorInfo* info = s.info();
      info && (info->reason != CodeName(s.code()) || !info->metadata.empty())) {
    const std::string facts = MetadataText(*info);
    std::cerr << "  reason: " << s.reason() << (facts.empty() ? "" : " (" + facts + ")")
              << "\n";
  }
  if (s.code() == Code::kUnavailable && !server_address.empty()) {
    std::cerr << "  is luxpose-server running at " << Quoted(server_address)
              << "? give its address with --server HOST:PORT or LUXPOSE_SERVER\n";
  }
  if (json_errors) PrintJson({{"error", ErrorJson(s)}});
  return 1;
}

void PrintJson(const nlohmann::json& j) { std::cout << j.dump(2) << "\n"; }

ClientOptions ClientOptionsOf(const Globals& g) {
  ClientOptions c(g.server, std::chrono::milliseconds(g.timeout_ms), g.token);
  auto pem = [](const std::string& path) -> std::string {
    if (path.empty()) return "";
    auto text = ReadFile(path);
    if (!text.ok()) std::exit(Fail(text.status()));
    return *text;
  };
  c.tls_ca = pem(g.tls_ca);
  c.tls_cert = pem(g.tls_cert);
  c.tls_key = pem(g.tls_key);
  c.tls_server_name = g.tls_server_name;
  return c;
}

void OnParsed(CLI::App* cmd, Globals& g, Action run) {
  cmd->add_flag("--json", g.json, "print exactly one JSON document");
  cmd->callback([&g, run = std::move(run)] { g.action = run; });
}

// --since: seconds since the Unix epoch, or a UTC date YYYY-MM-DD[THH:MM[:SS]][Z].
Result<int64_t> ParseSince(const std::string& text) {
  if (text.empty()) return int64_t{0};
  char* end = nullptr;
  const long long seconds = std::strtoll(text.c_str(), &end, 10);
  if (end == text.c_str() + text.size() && seconds >= 0) return int64_t{seconds};
  std::tm tm{};
  for (const char* format : {"%Y-%m-%dT%H:%M:%S", "%Y-%m-%dT%H:%M", "%Y-%m-%d"}) {
    tm = std::tm{};
    const char* rest = strptime(text.c_str(), format, &tm);
    if (rest && (*rest == '\0' || (rest[0] == 'Z' && rest[1] == '\0')))
      return int64_t{timegm(&tm)};
  }
  return InvalidArgument(
      "--since is neither seconds since the Unix epoch nor a UTC date: accepted e.g. "
      "1765929600, 2026-12-17 or 2026-12-17T08:30:00Z");
}

}  // namespace luxpose::cli
