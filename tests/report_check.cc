#include "tests/report_check.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "testing/temp_dir.h"

extern char** environ;

namespace luxpose::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kColorMinPixels = 20;
constexpr int kInkTolerance = 24;  // max channel difference still counted as background
constexpr int kChromaticSpread = 60;  // max - min channel of a saturated pixel
constexpr int kMaxWindowHeight = 16384;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string FindChromium(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (const char* env = std::getenv("LUXPOSE_CHROMIUM"); env != nullptr && *env != '\0') {
    return env;
  }
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::vector<std::string> folders;
  for (std::string dir; std::getline(dirs, dir, ':');) folders.push_back(dir);
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    for (const std::string& dir : folders) {
      fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
      if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
  }
  return "";
}

struct BrowserRun {
  std::string error;  // empty when the browser exited 0 in time
  std::string out;
  std::string err;
};

// Runs the browser in a process group of its own, stdout and stderr to files in `dir`.
// On exit or timeout the whole group is killed before the browser is reaped, so the
// group id cannot have been reused and nothing it started outlives the run.
BrowserRun RunBrowser(const std::string& binary, const std::vector<std::string>& args,
                      const fs::path& dir, std::chrono::seconds timeout) {
  BrowserRun run;
  const fs::path out_path = dir / "stdout";
  const fs::path err_path = dir / "stderr";
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(binary.c_str()));
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);

  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, 1, out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, 2, err_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = 0;
  int spawned = posix_spawn(&pid, binary.c_str(), &files, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attr);
  if (spawned != 0) {
    run.error = "cannot start " + binary + ": " + std::strerror(spawned);
    return run;
  }

  const auto deadline = Clock::now() + timeout;
  bool exited = false;
  while (!exited && Clock::now() < deadline) {
    siginfo_t info{};
    if (waitid(P_PID, pid, &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == pid) {
      exited = true;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  kill(-pid, SIGKILL);
  int wait_status = 0;
  waitpid(pid, &wait_status, 0);

  run.out = ReadFile(out_path);
  run.err = ReadFile(err_path);
  if (!exited) {
    run.error = "browser timed out after " + std::to_string(timeout.count()) + " s";
  } else if (!WIFEXITED(wait_status) || WEXITSTATUS(wait_status) != 0) {
    run.error = "browser failed (wait status " + std::to_string(wait_status) + ")";
  }
  return run;
}

std::vector<std::string> BrowserArgs(const fs::path& profile, int width, int height) {
  return {"--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
          "--force-device-scale-factor=1",
          "--window-size=" + std::to_string(width) + "," + std::to_string(height),
          "--user-data-dir=" + profile.string(), "--no-first-run",
          "--no-default-browser-check", "--disable-extensions", "--disable-sync",
          "--disable-background-networking", "--disable-component-update",
          "--disable-dev-shm-usage", "--mute-audio",
          // Nothing the page could ask for resolves: the check runs offline by design.
          "--host-resolver-rules=MAP * ~NOTFOUND"};
}

void AppendUtf8(std::string& out, unsigned long code) {
  if (code < 0x80) {
    out += static_cast<char>(code);
  } else if (code < 0x800) {
    out += static_cast<char>(0xC0 | (code >> 6));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else if (code < 0x10000) {
    out += static_cast<char>(0xE0 | (code >> 12));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (code >> 18));
    out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  }
}

// Text or an attribute value as the DOM serializer escaped it, unescaped: the named
// entities it writes (&amp; &lt; &gt; &quot; &nbsp;) and numeric ones.
std::string Unescape(std::string_view text) {
  static const std::pair<std::string_view, std::string_view> kNamed[] = {
      {"amp", "&"},   {"lt", "<"},   {"gt", ">"},
      {"quot", "\""}, {"apos", "'"}, {"nbsp", "\xC2\xA0"}};
  std::string out;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t amp = text.find('&', pos);
    size_t semi = amp == std::string_view::npos ? amp : text.find(';', amp);
    if (semi == std::string_view::npos || semi - amp > 10) {
      out += text.substr(pos);
      break;
    }
    out += text.substr(pos, amp - pos);
    std::string_view name = text.substr(amp + 1, semi - amp - 1);
    bool known = false;
    if (name.size() > 1 && name[0] == '#') {
      bool hex = name[1] == 'x' || name[1] == 'X';
      std::string digits(name.substr(hex ? 2 : 1));
      char* end = nullptr;
      unsigned long code = std::strtoul(digits.c_str(), &end, hex ? 16 : 10);
      if (!digits.empty() && *end == '\0' && code <= 0x10FFFF) {
        AppendUtf8(out, code);
        known = true;
      }
    }
    for (const auto& [entity, replacement] : kNamed) {
      if (name == entity) {
        out += replacement;
        known = true;
      }
    }
    if (!known) out += text.substr(amp, semi + 1 - amp);
    pos = semi + 1;
  }
  return out;
}

struct Tag {
  std::string name;                          // lower case; "/tr" for an end tag
  std::map<std::string, std::string> attrs;  // unescaped values
  size_t end = 0;                            // just past the '>'
};

// The tag starting at html[pos] == '<'.
Tag ParseTag(std::string_view html, size_t pos) {
  Tag tag;
  size_t i = pos + 1;
  auto is_name = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '/' ||
           c == '_' || c == ':';
  };
  while (i < html.size() && is_name(html[i])) {
    tag.name += static_cast<char>(std::tolower(static_cast<unsigned char>(html[i++])));
  }
  while (i < html.size() && html[i] != '>') {
    if (std::isspace(static_cast<unsigned char>(html[i])) || html[i] == '/') {
      ++i;
      continue;
    }
    std::string name;
    while (i < html.size() && !std::isspace(static_cast<unsigned char>(html[i])) &&
           html[i] != '=' && html[i] != '>') {
      name += static_cast<char>(std::tolower(static_cast<unsigned char>(html[i++])));
    }
    std::string value;
    if (i < html.size() && html[i] == '=') {
      ++i;
      char quote = i < html.size() ? html[i] : '\0';
      if (quote == '"' || quote == '\'') {
        size_t close = html.find(quote, i + 1);
        if (close == std::string_view::npos) close = html.size();
        value = Unescape(html.substr(i + 1, close - i - 1));
        i = close + 1;
      } else {
        size_t start = i;
        while (i < html.size() && !std::isspace(static_cast<unsigned char>(html[i])) &&
               html[i] != '>') {
          ++i;
        }
        value = Unescape(html.substr(start, i - start));
      }
    }
    if (!name.empty()) tag.attrs[name] = value;
  }
  tag.end = std::min(i + 1, html.size());
  return tag;
}

// The element with id="<id>": its start tag's position and its inner HTML up to
// `end_tag`; nullopt when absent.
std::optional<std::string_view> InnerHtml(std::string_view dom, std::string_view id,
                                          std::string_view end_tag) {
  size_t at = dom.find("id=\"" + std::string(id) + "\"");
  if (at == std::string_view::npos) return std::nullopt;
  size_t open = dom.find('>', at);
  if (open == std::string_view::npos) return std::nullopt;
  size_t close = dom.find(end_tag, open);
  if (close == std::string_view::npos) return std::nullopt;
  return dom.substr(open + 1, close - open - 1);
}

std::optional<double> ParseNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  double value = std::strtod(text.c_str(), &end);
  if (*end != '\0') return std::nullopt;
  return value;
}

void ParseFigures(std::string_view dom, bool expected, ReportCheck& result) {
  std::optional<std::string_view> table = InnerHtml(dom, "figures-table", "</table>");
  if (!table) {
    if (expected)
      result.errors.push_back("no figures table (id=\"figures-table\") in the DOM");
    return;
  }
  std::string model;
  bool in_row = false;
  for (size_t pos = table->find('<'); pos != std::string_view::npos;
       pos = table->find('<', pos + 1)) {
    Tag tag = ParseTag(*table, pos);
    if (tag.name == "tr") {
      in_row = tag.attrs.count("data-model") > 0;
      model = in_row ? tag.attrs["data-model"] : "";
      if (in_row) result.figures[model];
    } else if (tag.name == "/tr") {
      in_row = false;
    } else if (in_row && tag.attrs.count("data-key") > 0) {
      result.figures[model][tag.attrs["data-key"]] = ParseNumber(tag.attrs["data-value"]);
    }
  }
}

void ParseRenderStatus(std::string_view dom, ReportCheck& result) {
  std::optional<std::string_view> text = InnerHtml(dom, "render-status", "</pre>");
  if (!text) {
    result.errors.push_back("no <pre id=\"render-status\"> in the DOM");
    return;
  }
  nlohmann::json status = nlohmann::json::parse(Unescape(*text), nullptr, false);
  if (!status.is_object()) {
    result.errors.push_back(
        "render status is not a JSON object (did the page's script run?): " +
        std::string(text->substr(0, 200)));
    return;
  }
  result.render_status = status;
  if (status.contains("errors") && status["errors"].is_array()) {
    for (const auto& e : status["errors"]) {
      result.page_errors.push_back(e.is_string() ? e.get<std::string>() : e.dump());
    }
  }
  if (!status.contains("charts") || !status["charts"].is_array()) {
    result.errors.push_back("render status has no \"charts\" list");
    return;
  }
  for (const auto& c : status["charts"]) {
    if (!c.is_object()) continue;
    ChartCheck chart;
    auto number = [&](const char* key) {
      return c.contains(key) && c[key].is_number() ? c[key].get<double>() : 0.0;
    };
    chart.id = c.contains("id") && c["id"].is_string() ? c["id"].get<std::string>() : "";
    chart.points = static_cast<int>(number("points"));
    chart.rect = {static_cast<int>(std::lround(number("x"))),
                  static_cast<int>(std::lround(number("y"))),
                  static_cast<int>(std::lround(number("w"))),
                  static_cast<int>(std::lround(number("h")))};
    result.charts.push_back(chart);
  }
}

void InspectPixels(const cv::Mat& image, ChartCheck& chart) {
  const cv::Rect wanted(chart.rect.x, chart.rect.y, chart.rect.width, chart.rect.height);
  const cv::Mat region = image(wanted);
  std::unordered_map<uint32_t, int> histogram;
  for (int y = 0; y < region.rows; ++y) {
    const cv::Vec3b* row = region.ptr<cv::Vec3b>(y);
    for (int x = 0; x < region.cols; ++x) {
      ++histogram[row[x][0] | (row[x][1] << 8) | (row[x][2] << 16)];
    }
  }
  uint32_t background = 0;
  int background_count = -1;
  for (const auto& [color, count] : histogram) {
    if (count > background_count) {
      background = color;
      background_count = count;
    }
    if (count >= kColorMinPixels) ++chart.colors;
  }
  for (const auto& [color, count] : histogram) {
    int spread = 0;
    int lo = 255, hi = 0;
    for (int shift = 0; shift < 24; shift += 8) {
      int channel = (color >> shift) & 0xFF;
      spread = std::max(
          spread, std::abs(channel - static_cast<int>((background >> shift) & 0xFF)));
      lo = std::min(lo, channel);
      hi = std::max(hi, channel);
    }
    if (spread > kInkTolerance) chart.ink_pixels += count;
    if (hi - lo >= kChromaticSpread) chart.chromatic_pixels += count;
  }
}

void CheckPixels(const fs::path& png, const ReportCheckOptions& options,
                 ReportCheck& result) {
  cv::Mat image = cv::imread(png.string(), cv::IMREAD_COLOR);
  if (image.empty()) {
    result.errors.push_back("cannot read the screenshot " + png.string());
    return;
  }
  const cv::Rect bounds(0, 0, image.cols, image.rows);
  for (ChartCheck& chart : result.charts) {
    const cv::Rect wanted(chart.rect.x, chart.rect.y, chart.rect.width,
                          chart.rect.height);
    if (wanted.area() <= 0 || (wanted & bounds) != wanted) {
      result.errors.push_back(
          chart.id + ": rectangle " + std::to_string(wanted.x) + "," +
          std::to_string(wanted.y) + " " + std::to_string(wanted.width) + "x" +
          std::to_string(wanted.height) + " is not inside the " +
          std::to_string(image.cols) + "x" + std::to_string(image.rows) + " screenshot");
      continue;
    }
    InspectPixels(image, chart);
    chart.drawn = chart.ink_pixels >= options.min_ink_pixels &&
                  chart.colors >= options.min_colors &&
                  chart.chromatic_pixels >= options.min_chromatic_pixels;
    if (!chart.drawn) {
      result.errors.push_back(
          chart.id + " looks blank: " + std::to_string(chart.ink_pixels) +
          " ink pixels, " + std::to_string(chart.colors) + " colours, " +
          std::to_string(chart.chromatic_pixels) + " saturated pixels");
    }
  }
}

void CheckReport(const std::string& html_path, const ReportCheckOptions& options,
                 const fs::path& scratch, ReportCheck& result) {
  const std::string chromium = FindChromium(options.chromium);
  if (chromium.empty()) {
    result.errors.push_back(
        "no Chromium found: install chromium or set LUXPOSE_CHROMIUM");
    return;
  }
  std::error_code ec;
  const fs::path html = fs::absolute(html_path, ec);
  if (ec || !fs::is_regular_file(html)) {
    result.errors.push_back("no such file: " + html_path);
    return;
  }
  const std::string url = "file://" + html.string();

  std::vector<std::string> args =
      BrowserArgs(scratch / "profile-dom", options.window_width, 1000);
  args.push_back("--dump-dom");
  args.push_back(url);
  BrowserRun dom = RunBrowser(chromium, args, scratch, options.timeout);
  result.browser_log = dom.err;
  if (!dom.error.empty()) {
    result.errors.push_back("--dump-dom: " + dom.error);
    return;
  }
  result.dom = dom.out;
  ParseRenderStatus(result.dom, result);
  ParseFigures(result.dom, options.expect_figures_table, result);
  if (result.render_status.is_null()) return;
  for (const std::string& id : options.expected_charts) {
    if (result.chart(id) == nullptr) {
      result.errors.push_back("render status does not list " + id);
    }
  }

  // The screenshot window is as tall as the page, so it shows every chart.
  int height = 1000;
  const nlohmann::json& status = result.render_status;
  if (status.contains("page") && status["page"].is_object() &&
      status["page"].contains("height") && status["page"]["height"].is_number()) {
    height =
        std::clamp(static_cast<int>(std::ceil(status["page"]["height"].get<double>())),
                   100, kMaxWindowHeight);
  }
  const fs::path png = options.screenshot_path.empty()
                           ? scratch / "report.png"
                           : fs::path(options.screenshot_path);
  args = BrowserArgs(scratch / "profile-shot", options.window_width, height);
  args.push_back("--screenshot=" + png.string());
  args.push_back(url);
  BrowserRun shot = RunBrowser(chromium, args, scratch, options.timeout);
  result.browser_log += shot.err;
  if (!shot.error.empty()) {
    result.errors.push_back("--screenshot: " + shot.error);
    return;
  }
  CheckPixels(png, options, result);
}

}  // namespace

const ChartCheck* ReportCheck::chart(std::string_view id) const {
  for (const ChartCheck& c : charts) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

std::string ReportCheck::Describe() const {
  std::ostringstream out;
  for (const std::string& e : errors) out << "error: " << e << "\n";
  for (const std::string& e : page_errors) out << "page error: " << e << "\n";
  for (const ChartCheck& c : charts) {
    out << c.id << ": " << c.points << " points, rect " << c.rect.x << "," << c.rect.y
        << " " << c.rect.width << "x" << c.rect.height << ", " << c.ink_pixels << " ink, "
        << c.colors << " colours, " << c.chromatic_pixels << " saturated, "
        << (c.drawn ? "drawn" : "NOT drawn") << "\n";
  }
  if (!ok()) out << "--- browser stderr ---\n" << browser_log;
  return out.str();
}

ReportCheck CheckReportHtml(const std::string& html_path,
                            const ReportCheckOptions& options) {
  const auto start = Clock::now();
  ReportCheck result;
  TempDir scratch;
  CheckReport(html_path, options, scratch.path(), result);
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace luxpose::testing
