// luxposectl capture against a real server, through a real cv::VideoCapture backend: a
// rig run recorded as an MJPG AVI (luxpose-rig --video) is captured stop after stop,
// without a prompt, with a light command, and at a pseudo-terminal's prompt, stopped
// and resumed; what it writes uploads as it is.
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "formats/frame_manifest.h"
#include "tests/cli_fixture.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CommandResult;

constexpr int kFramesPerStop = 6;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)),
                     std::istreambuf_iterator<char>());
}

// The measured z a line "PREFIX 338.7 mm ..." shows; NaN when there is none.
double MeasuredAfter(const std::string& shown, const std::string& prefix) {
  const size_t at = shown.find(prefix);
  if (at == std::string::npos) return NAN;
  return std::strtod(shown.c_str() + at + prefix.size(), nullptr);
}

// luxposectl on a pseudo-terminal: what it shows is read as it comes, and lines are
// typed into it as an operator would.
class Terminal {
 public:
  explicit Terminal(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    std::string bin = LUXPOSECTL_BIN;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = forkpty(&master_, nullptr, nullptr, nullptr);
    if (pid_ == 0) {
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Terminal() {
    if (master_ >= 0) close(master_);
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  // Reads until `text` shows after what was waited for before; false after 60 s or
  // when the program has closed the terminal.
  bool WaitFor(const std::string& text) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (shown_.find(text, seen_) == std::string::npos) {
      if (std::chrono::steady_clock::now() > deadline || !ReadSome()) return false;
    }
    seen_ = shown_.find(text, seen_) + text.size();
    return true;
  }
  void Type(const std::string& text) {
    EXPECT_EQ(write(master_, text.data(), text.size()),
              static_cast<ssize_t>(text.size()));
  }
  // Reads the rest and returns the exit status.
  int Wait() {
    while (ReadSome()) {
    }
    int status = 0;
    waitpid(pid_, &status, 0);
    waited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  const std::string& shown() const { return shown_; }

 private:
  bool ReadSome() {
    pollfd p{master_, POLLIN, 0};
    if (poll(&p, 1, 1000) == 0) return true;
    char buf[4096];
    const ssize_t n = read(master_, buf, sizeof buf);
    if (n <= 0) return false;  // EIO once the program has closed its end
    shown_.append(buf, n);
    return true;
  }

  int master_ = -1;
  pid_t pid_ = -1;
  bool waited_ = false;
  std::string shown_;
  size_t seen_ = 0;
};

class CaptureTest : public testing::CliFixture {
 protected:
  // Once for the suite: a rig run of 5 stops (z 300..500 mm by 50) of kFramesPerStop
  // frames each at 640x480, written as frames and as `run.avi`.
  static void SetUpTestSuite() {
    rendered_ = new testing::TempDir();
    std::string cmd = std::string(LUXPOSE_RIG_BIN) + " --out '" + Rail() + "' --video '" +
                      Video() +
                      "' --z-from 300 --z-to 500 --z-step 50 --width 640 --height 480 "
                      "--lux-from 60 --lux-to 60 --frames-per-stop " +
                      std::to_string(kFramesPerStop) + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  static void TearDownTestSuite() { delete rendered_; }
  static std::string Rail() { return (rendered_->path() / "rail").string(); }
  static std::string Video() { return (rendered_->path() / "run.avi").string(); }

  // The camera `cam`, registered with the run's intrinsics.
  void SetUp() override {
    CliFixture::SetUp();
    rail_ = Rail();
    video_ = Video();
    CtlJson({"camera", "add", "cam", "--intrinsics", rail_ + "/intrinsics.yml",
             "--marker-mm", "40", "--single-range"});
  }
  std::vector<std::string> Capture(const std::string& out,
                                   std::vector<std::string> extra) {
    std::vector<std::string> args = {"capture",
                                     "cam",
                                     "--device",
                                     video_,
                                     "--out",
                                     out,
                                     "--z-from",
                                     "300",
                                     "--z-to",
                                     "500",
                                     "--z-step",
                                     "50",
                                     "--frames-per-stop",
                                     std::to_string(kFramesPerStop)};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  std::string Out(const std::string& name) { return (dir_.path() / name).string(); }
  // The rail's frames as an image sequence, seq/img_%04d.png, with the frames of stop
  // `blank` (from 0) showing no marker.
  std::string SequenceWithBlankStop(int blank) {
    const fs::path seq = dir_.path() / "seq";
    fs::create_directories(seq);
    const cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(128));
    for (int i = 0; i < 5 * kFramesPerStop; ++i) {
      char from[32], to[32];
      std::snprintf(from, sizeof from, "stop%04d_f%03d.png", i / kFramesPerStop,
                    i % kFramesPerStop);
      std::snprintf(to, sizeof to, "img_%04d.png", i);
      if (i / kFramesPerStop == blank) {
        EXPECT_TRUE(cv::imwrite((seq / to).string(), grey));
      } else {
        fs::copy_file(fs::path(rail_) / from, seq / to);
      }
    }
    return (seq / "img_%04d.png").string();
  }

  static testing::TempDir* rendered_;
  std::string rail_, video_;
};

testing::TempDir* CaptureTest::rendered_ = nullptr;

// Captured straight through the recording, every stop is found where it is, and the
// folder uploads whole: the server measures each stop exactly as capture did.
TEST_F(CaptureTest, ARecordingCapturedWithoutPromptUploadsWhole) {
  const std::string out = Out("captured");
  CommandResult text = Ctl(Capture(out, {"--no-prompt", "--lux", "60"}));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NEAR(MeasuredAfter(text.out, "stop 3/5: z 400 mm, measured "), 400, 8)
      << text.out;
  EXPECT_NE(text.out.find("upload with: luxposectl upload cam --frames " + out),
            std::string::npos)
      << text.out;

  json again = CtlJson(Capture(Out("again"), {"--no-prompt", "--lux", "60"}));
  const json& taken = again["runs"][0]["taken"];
  ASSERT_EQ(taken.size(), 5u);
  json upload = CtlJson({"upload", "cam", "--frames", out});
  EXPECT_EQ(upload["accepted"], 5);
  EXPECT_EQ(upload["rejected"], 0);
  ASSERT_EQ(upload["detections"].size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    const double true_z = 300 + 50.0 * i;
    const double measured = taken[i]["measured_z_mm"];
    EXPECT_EQ(taken[i]["true_z_mm"], true_z);
    EXPECT_EQ(taken[i]["frames"], kFramesPerStop);
    EXPECT_NEAR(measured, true_z, 0.02 * true_z) << "stop " << i;
    EXPECT_NEAR(upload["detections"][i]["measured_z_mm"].get<double>(), measured, 1e-6)
        << "stop " << i;
  }
  auto stops = ReadFrameManifest(out);
  ASSERT_TRUE(stops.ok()) << stops.status().ToString();
  ASSERT_EQ(stops->size(), 5u);
  EXPECT_EQ((*stops)[4].frame_paths.size(), static_cast<size_t>(kFramesPerStop));
  EXPECT_EQ((*stops)[4].truth.measured.lux, 60);
}

// --lux-command runs once per stop, with the stop's position in its environment; its
// output is each stop's lux in the manifest.
TEST_F(CaptureTest, TheLuxCommandRunsOncePerStop) {
  const std::string out = Out("lit"), log = Out("z.log");
  CommandResult r =
      Ctl(Capture(out, {"--no-prompt", "--lux-command",
                        "echo \"$LUXPOSE_STOP $LUXPOSE_X_MM $LUXPOSE_Z_MM\" >> '" + log +
                            "'; echo ' 123.5 '"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Slurp(log), "1 0 300\n2 0 350\n3 0 400\n4 0 450\n5 0 500\n");
  auto stops = ReadFrameManifest(out);
  ASSERT_TRUE(stops.ok()) << stops.status().ToString();
  ASSERT_EQ(stops->size(), 5u);
  for (const FrameStop& s : *stops) EXPECT_EQ(s.truth.measured.lux, 123.5);
}

// Each failure is one clear message and a non-zero exit, and keeps what was written:
// a light command that prints no number, a recording that ends before the last stop, a
// device that does not open, a folder that already holds a capture.
TEST_F(CaptureTest, FailuresSayWhatIsKeptAndResumeContinues) {
  CommandResult bad =
      Ctl(Capture(Out("bad"), {"--no-prompt", "--lux-command", "echo bright"}));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("stop 1/5: --lux-command 'echo bright' printed 'bright', not a "
                         "number of lux"),
            std::string::npos)
      << bad.err;

  const std::string out = Out("long");
  std::vector<std::string> longer = Capture(out, {"--no-prompt", "--lux", "60"});
  *std::find(longer.begin(), longer.end(), "500") = "600";
  CommandResult ended = Ctl(longer);
  EXPECT_NE(ended.exit_code, 0);
  EXPECT_NE(
      ended.err.find("OUT_OF_RANGE: stop 6/7: '" + video_ + "' gave no frame after 30"),
      std::string::npos)
      << ended.err;
  EXPECT_NE(ended.err.find("5 of 7 stops are in " + out +
                           "/manifest.csv, --resume continues from stop 6"),
            std::string::npos)
      << ended.err;
  auto stops = ReadFrameManifest(out);
  ASSERT_TRUE(stops.ok()) << stops.status().ToString();
  EXPECT_EQ(stops->size(), 5u);

  CommandResult twice = Ctl(Capture(out, {"--no-prompt", "--lux", "60"}));
  EXPECT_NE(twice.exit_code, 0);
  EXPECT_NE(twice.err.find("already holds a capture (manifest.csv): --resume continues"),
            std::string::npos)
      << twice.err;

  std::vector<std::string> missing = Capture(Out("none"), {"--no-prompt", "--lux", "60"});
  missing[3] = Out("no-such.avi");
  CommandResult closed = Ctl(missing);
  EXPECT_NE(closed.exit_code, 0);
  EXPECT_NE(closed.err.find("--device: OpenCV's VideoCapture opened nothing at"),
            std::string::npos)
      << closed.err;
}

// At a terminal each stop waits for Enter and asks the light; the input ending after
// two stops keeps them, and --resume asks from stop 3 on (the recording's frames of the
// stops kept skipped) until the manifest holds every stop once.
TEST_F(CaptureTest, APromptedCaptureStoppedAfterTwoStopsResumesAtTheThird) {
  const std::string out = Out("prompted");
  std::vector<std::string> args = Capture(out, {"--server", server_->address()});
  {
    Terminal t(args);
    for (const char* z : {"z 300 mm", "z 350 mm"}) {
      ASSERT_TRUE(t.WaitFor(std::string(z) + " and press Enter")) << t.shown();
      t.Type("\n");
      ASSERT_TRUE(t.WaitFor("lux at the marker: ")) << t.shown();
      t.Type("80\n");
    }
    ASSERT_TRUE(t.WaitFor("stop 2/5: z 350 mm, measured")) << t.shown();
    ASSERT_TRUE(t.WaitFor("stop 3/5: move the marker to x 0, y 0, z 400 mm"))
        << t.shown();
    t.Type("\x04");  // end of input
    EXPECT_EQ(t.Wait(), 1) << t.shown();
    EXPECT_NE(t.shown().find("stop 3/5: the input ended; 2 of 5 stops are in"),
              std::string::npos)
        << t.shown();
  }
  args.push_back("--resume");
  Terminal t(args);
  ASSERT_TRUE(t.WaitFor("2 of 5 stops already in " + out +
                        "/manifest.csv (kept); continuing at stop 3"))
      << t.shown();
  for (const char* stop : {"stop 3/5", "stop 4/5", "stop 5/5"}) {
    ASSERT_TRUE(t.WaitFor(std::string(stop) + ": move the marker")) << t.shown();
    t.Type("\n");
    ASSERT_TRUE(t.WaitFor("lux at the marker: ")) << t.shown();
    t.Type("80\n");
  }
  EXPECT_EQ(t.Wait(), 0) << t.shown();
  EXPECT_EQ(t.shown().find("stop 1/5: move"), std::string::npos) << t.shown();
  EXPECT_NEAR(MeasuredAfter(t.shown(), "stop 3/5: z 400 mm, measured "), 400, 8)
      << t.shown();

  auto stops = ReadFrameManifest(out);
  ASSERT_TRUE(stops.ok()) << stops.status().ToString();
  ASSERT_EQ(stops->size(), 5u);
  std::set<int> numbers;
  for (const FrameStop& s : *stops) {
    numbers.insert(*s.truth.stop);
    EXPECT_EQ(s.frame_paths.size(), static_cast<size_t>(kFramesPerStop));
    EXPECT_EQ(s.truth.true_z_mm, 300 + 50.0 * *s.truth.stop);
  }
  EXPECT_EQ(numbers, (std::set<int>{0, 1, 2, 3, 4}));
}

// A stop whose frames show no marker: at the prompt it is said and taken again (here on
// the next stop's frames of the sequence); with --no-prompt the capture fails naming it,
// the stops before it kept.
TEST_F(CaptureTest, AStopWithoutTheMarkerIsTakenAgainOrFails) {
  const std::string seq = SequenceWithBlankStop(1);
  std::vector<std::string> args = Capture(Out("retried"), {"--lux", "70"});
  args[3] = seq;
  *std::find(args.begin(), args.end(), "500") = "350";
  args.insert(args.end(), {"--server", server_->address()});
  Terminal t(args);
  ASSERT_TRUE(t.WaitFor("stop 1/2: move the marker")) << t.shown();
  t.Type("\n");
  ASSERT_TRUE(t.WaitFor("stop 2/2: move the marker")) << t.shown();
  t.Type("\n");
  ASSERT_TRUE(
      t.WaitFor("stop 2/2: marker not found: tracked marker not found in any of "
                "the 6 frames used"))
      << t.shown();
  ASSERT_TRUE(t.WaitFor("take the stop again")) << t.shown();
  ASSERT_TRUE(t.WaitFor("stop 2/2: move the marker to x 0, y 0, z 350 mm")) << t.shown();
  t.Type("\n");
  EXPECT_EQ(t.Wait(), 0) << t.shown();
  auto retried = ReadFrameManifest(Out("retried"));
  ASSERT_TRUE(retried.ok()) << retried.status().ToString();
  EXPECT_EQ(retried->size(), 2u);

  std::vector<std::string> fails = Capture(Out("failed"), {"--no-prompt", "--lux", "70"});
  fails[3] = seq;
  CommandResult r = Ctl(fails);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("FAILED_PRECONDITION: stop 2/5 (x 0, y 0, z 350 mm): marker not "
                       "found: tracked marker not found"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("1 of 5 stops are in"), std::string::npos) << r.err;
}

// With --plan every run goes into its own folder, named as luxpose-rig --plan names
// them, one after the other from the device.
TEST_F(CaptureTest, APlanIsCapturedRunByRunIntoItsFolders) {
  const std::string plan = Out("plan.json");
  std::ofstream(plan) << R"({"camera_id": "cam", "runs": [
      {"x_mm": 0, "y_mm": 0, "z_from_mm": 300, "z_to_mm": 400, "z_step_mm": 50,
       "lux_from": 50, "lux_to": 70, "why": "near"},
      {"x_mm": 0, "y_mm": 0, "z_from_mm": 450, "z_to_mm": 500, "z_step_mm": 50,
       "lux_from": 50, "lux_to": 70, "why": "far"}]})";
  const std::string out = Out("planned");
  CommandResult r = Ctl({"capture", "cam", "--device", video_, "--out", out, "--plan",
                         plan, "--no-prompt", "--lux", "60", "--frames-per-stop",
                         std::to_string(kFramesPerStop)});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("run 2/2: 2 stops into " + out + "/run02"), std::string::npos)
      << r.out;
  EXPECT_NEAR(MeasuredAfter(r.out, "stop 2/2: z 500 mm, measured "), 500, 10) << r.out;
  auto near = ReadFrameManifest(out + "/run01");
  auto far = ReadFrameManifest(out + "/run02");
  ASSERT_TRUE(near.ok() && far.ok());
  EXPECT_EQ(near->size(), 3u);
  EXPECT_EQ(far->size(), 2u);
}

}  // namespace
}  // namespace luxpose
