// luxposectl make-marker and make-board: the images come out at their true size for the
// dpi, and a detector reads them back. calibrate-intrinsics recovers the intrinsics the
// rig rendered its board views with.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/test_support.h"
#include "vision/detector.h"
#include "vision/intrinsics_yaml.h"
#include "vision/png_dpi.h"

namespace luxpose {
namespace {

using nlohmann::json;
using testing::RunCtl;

// No server is needed: the commands draw locally.
json Make(std::vector<std::string> args) {
  args.push_back("--json");
  testing::CommandResult r = RunCtl("127.0.0.1:1", args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json();
}

TEST(Printables, MarkersPrintAtTheirSizeAndAreFound) {
  testing::TempDir dir;
  for (std::string dictionary : {"DICT_6X6_250", "apriltag:tag36h11"}) {
    std::string out = (dir.path() / "marker.png").string();
    json j = Make({"make-marker", "--dictionary", dictionary, "--id", "17", "--mm", "50",
                   "--dpi", "254", "--out", out});
    // 254 dpi is 10 px per mm; a 6x6 marker's 8 cells of 6.25 mm round to 62 px.
    cv::Mat image = cv::imread(out, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty());
    EXPECT_EQ(j["width_px"], image.cols);
    EXPECT_NEAR(j["width_mm"].get<double>(), image.cols / 10.0, 1e-9);
    // The page seen head-on from 1 m by a camera of 1000 px focal length: 0.1 px per
    // printed pixel.
    cv::Mat frame(1000, 1000, CV_8UC1, cv::Scalar(255));
    cv::Mat small;
    cv::resize(image, small, cv::Size(), 0.1, 0.1, cv::INTER_AREA);
    small.copyTo(frame(cv::Rect(300, 300, small.cols, small.rows)));
    VisionConfig v;
    v.intrinsics = {1000, 1000, 500, 500, {}, 1000, 1000};
    v.marker.dictionary = dictionary;
    v.marker.side_mm = 50;
    auto d = (*vision::MarkerDetector::Make(v))->Detect(frame);
    ASSERT_TRUE(d.ok());
    ASSERT_EQ(d->markers.size(), 1u) << dictionary;
    EXPECT_EQ(d->markers[0].id, 17);
    EXPECT_NEAR(d->markers[0].z_mm, 1000, 30) << dictionary;  // cells rounded to 63 px
  }
}

TEST(Printables, BoardsHaveTheirSquaresAndMarkers) {
  testing::TempDir dir;
  std::string charuco = (dir.path() / "charuco.png").string();
  json j = Make({"make-board", "--board", "charuco", "--squares", "7x5", "--square-mm",
                 "40", "--marker-mm", "30", "--dictionary", "DICT_6X6_250", "--dpi",
                 "127", "--page", "a3", "--out", charuco});
  EXPECT_EQ(j["page"], "a3");
  EXPECT_DOUBLE_EQ(j["square_mm"].get<double>(), 40);
  // 127 dpi: 5 px per mm, 200 px per square, a square of margin each side.
  EXPECT_EQ(j["width_px"], 9 * 200);
  EXPECT_EQ(j["height_px"], 7 * 200);
  cv::Mat image = cv::imread(charuco, cv::IMREAD_GRAYSCALE);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(
      image, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250), corners, ids);
  EXPECT_EQ(ids.size(), 17u);  // 7x5 squares, markers in the white ones

  std::string chess = (dir.path() / "chess.png").string();
  Make({"make-board", "--board", "chessboard", "--squares", "9x6", "--square-mm", "25",
        "--out", chess});
  cv::Mat board = cv::imread(chess, cv::IMREAD_GRAYSCALE);
  std::vector<cv::Point2f> inner;
  EXPECT_TRUE(cv::findChessboardCorners(board, cv::Size(8, 5), inner));
}

// The PNG carries its dpi (a pHYs chunk, read back here and by OpenCV), and the size
// reported is the size drawn: cells are whole pixels.
TEST(Printables, PngsCarryTheirDpiAndTheTrueSize) {
  testing::TempDir dir;
  const std::string out = (dir.path() / "m.png").string();
  json j = Make({"make-marker", "--dictionary", "DICT_4X4_50", "--mm", "40", "--dpi",
                 "300", "--out", out});
  std::ifstream in(out, std::ios::binary);
  const std::string png((std::istreambuf_iterator<char>(in)),
                        std::istreambuf_iterator<char>());
  EXPECT_NEAR(vision::PngDpi(png), 300, 0.01);
  EXPECT_FALSE(cv::imread(out, cv::IMREAD_GRAYSCALE).empty());
  // 40 mm / 6 cells at 300 dpi: 78.74 px, drawn as 79 px cells: 40.13 mm.
  EXPECT_NEAR(j["border_mm"].get<double>(), 6 * 79 / (300 / 25.4), 1e-9);
  EXPECT_NEAR(j["border_mm"].get<double>(), 40.13, 0.005);
  testing::CommandResult text =
      RunCtl("127.0.0.1:1", {"make-marker", "--dictionary", "DICT_4X4_50", "--out", out});
  EXPECT_NE(text.out.find("40.13 mm border"), std::string::npos) << text.out;
}

// The markers' side in `page` (a rendered page): the mean over every DICT_6X6_250
// marker found.
double MeanMarkerSidePx(const cv::Mat& page, int* found) {
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(
      page, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250), corners, ids);
  double side = 0;
  for (const auto& c : corners) {
    for (int k = 0; k < 4; ++k) side += cv::norm(c[k] - c[(k + 1) % 4]) / 4;
  }
  *found = static_cast<int>(ids.size());
  return ids.empty() ? 0 : side / ids.size();
}

// A .pdf --out is a page of the paper size with the board at its true size in the
// middle, turned to landscape when only so it fits: rendered by poppler at 150 dpi,
// the page is A4's pixels and the markers their size in mm.
TEST(Printables, PdfsAreAPageWithTheBoardAtItsTrueSize) {
  testing::TempDir dir;
  const std::string pdf = (dir.path() / "board.pdf").string();
  json j = Make({"make-board", "--square-mm", "30", "--marker-mm", "22", "--out", pdf});
  EXPECT_EQ(j["format"], "pdf");
  EXPECT_EQ(j["page"], "a4");
  // 7x5 squares of 30 mm with a square's margin: 270 x 210 mm, only landscape.
  EXPECT_DOUBLE_EQ(j["page_width_mm"].get<double>(), 297);
  EXPECT_DOUBLE_EQ(j["page_height_mm"].get<double>(), 210);
  const std::string png = (dir.path() / "page").string();
  ASSERT_EQ(
      std::system(("pdftoppm -r 150 -gray -png -singlefile " + pdf + " " + png).c_str()),
      0);
  const cv::Mat page = cv::imread(png + ".png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(page.empty());
  EXPECT_NEAR(page.cols, 297 / 25.4 * 150, 1.0);
  EXPECT_NEAR(page.rows, 210 / 25.4 * 150, 1.0);
  int found = 0;
  const double side = MeanMarkerSidePx(page, &found);
  EXPECT_EQ(found, 17);  // a 7x5 ChArUco board's markers
  const double marker_mm = j["square_mm"].get<double>() * 22 / 30;
  EXPECT_NEAR(side / (150 / 25.4), marker_mm, 0.3) << side << " px";

  const std::string text = RunCtl("127.0.0.1:1", {"make-marker", "--out", pdf}).out;
  EXPECT_NE(text.find("in the middle of the a4 page (210 x 297 mm); print it at 100%"),
            std::string::npos)
      << text;
  testing::CommandResult big =
      RunCtl("127.0.0.1:1", {"make-marker", "--mm", "300", "--out", pdf});
  EXPECT_EQ(big.exit_code, 1);
  EXPECT_NE(big.err.find("does not fit a4 (210.0 x 297.0 mm) either way"),
            std::string::npos)
      << big.err;
}

// The documented 7x5 board of 40 mm squares (360 x 280 mm with its margin) fits neither
// A4 (the default) nor Letter: refused with the largest square that fits; A3 takes it.
TEST(Printables, ABoardMustFitItsPage) {
  testing::TempDir dir;
  const std::string out = (dir.path() / "b.png").string();
  testing::CommandResult r = RunCtl("127.0.0.1:1", {"make-board", "--out", out});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("does not fit a4 (210 x 297 mm); the largest square that fits is "
                       "30 mm"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  r = RunCtl("127.0.0.1:1", {"make-board", "--page", "letter", "--out", out});
  EXPECT_NE(r.err.find("the largest square that fits is 30.8 mm"), std::string::npos)
      << r.err;
  r = RunCtl("127.0.0.1:1", {"make-board", "--page", "b5", "--out", out});
  EXPECT_NE(r.err.find("not one of a4, letter, a3"), std::string::npos) << r.err;
  json a4 = Make({"make-board", "--square-mm", "30", "--marker-mm", "22", "--out", out});
  EXPECT_EQ(a4["page"], "a4");
  Make({"make-board", "--page", "a3", "--out", out});
}

TEST(Printables, BadBoardsAndMarkersAreRefusedWithWhatIsAccepted) {
  testing::TempDir dir;
  std::string out = (dir.path() / "x.png").string();
  struct Case {
    std::vector<std::string> args;
    std::string fragment;
  };
  for (const Case& c : std::vector<Case>{
           {{"make-board", "--squares", "7by5"}, "accepted: COLSxROWS"},
           {{"make-board", "--squares", "2x5"}, "accepted: 3 to 100"},
           {{"make-board", "--marker-mm", "45"}, "below the square"},
           {{"make-board", "--dictionary", "DICT_4X4_50", "--squares", "12x12"},
            "needs 72"},
           {{"make-board", "--board", "circles"}, "accepted: charuco, chessboard"},
           {{"make-marker", "--id", "250"}, "accepted: 0 to 249"},
           {{"make-marker", "--dpi", "10"}, "accepted: 72 to 2400"},
       }) {
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--out", out});
    testing::CommandResult r = RunCtl("127.0.0.1:1", args);
    EXPECT_NE(r.exit_code, 0) << c.fragment;
    EXPECT_NE(r.err.find("INVALID_ARGUMENT"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
  }
}

TEST(Printables, CalibrateIntrinsicsFromRigBoardViews) {
  testing::TempDir dir;
  std::string views = (dir.path() / "views").string();
  std::string cmd = std::string(LUXPOSE_RIG_BIN) + " --out " + views +
                    " --board-views 8 --board charuco --squares 7x5 --square-mm 40 "
                    "--board-marker-mm 30 --width 1280 --height 720 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::string out = (dir.path() / "cam.yml").string();
  json j = Make({"calibrate-intrinsics", "--board", "charuco", "--squares", "7x5",
                 "--square-mm", "40", "--marker-mm", "30", "--dictionary", "DICT_6X6_250",
                 "--frames", views, "--out", out});
  EXPECT_EQ(j["views_used"], 8);
  EXPECT_EQ(j["views"].size(), 8u);
  EXPECT_LT(j["rms_px"].get<double>(), 0.5);
  EXPECT_NEAR(j["intrinsics"]["fx"].get<double>(), 1000, 10);  // the rig's f = 1000 px
  EXPECT_NEAR(j["intrinsics"]["fy"].get<double>(), 1000, 10);
  // A standard deviation for every fitted term, keyed as the intrinsics are; the truth
  // within a few of them.
  const json& sd = j["std_dev"];
  for (const char* term : {"fx", "fy", "cx", "cy"}) EXPECT_GT(sd[term].get<double>(), 0);
  EXPECT_NEAR(j["intrinsics"]["fx"].get<double>(), 1000, 4 * sd["fx"].get<double>());
  EXPECT_NEAR(j["intrinsics"]["cx"].get<double>(), 640, 4 * sd["cx"].get<double>());
  ASSERT_EQ(sd["distortion"].size(), j["intrinsics"]["distortion"].size());
  for (const json& d : sd["distortion"]) EXPECT_GT(d.get<double>(), 0);
  EXPECT_TRUE(j["warnings"].is_array());
  auto written = vision::ReadIntrinsicsYaml(out);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_EQ(written->width, 1280);
  EXPECT_DOUBLE_EQ(written->fx, j["intrinsics"]["fx"].get<double>());

  // Too few views: refused, saying how many corners each had.
  std::string few = (dir.path() / "few").string();
  std::filesystem::create_directories(few);
  for (int i = 0; i < 3; ++i) {
    std::string name = "view00" + std::to_string(i) + ".png";
    std::filesystem::copy_file(std::filesystem::path(views) / name,
                               std::filesystem::path(few) / name);
  }
  testing::CommandResult r =
      RunCtl("127.0.0.1:1", {"calibrate-intrinsics", "--frames", few, "--out", out});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("3 of 3 views"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at least 4"), std::string::npos) << r.err;
  r = RunCtl("127.0.0.1:1", {"calibrate-intrinsics", "--frames", few, "--out", out,
                             "--squares", "7by5"});
  EXPECT_NE(r.err.find("COLSxROWS"), std::string::npos) << r.err;

  // The views of a 7x5 board calibrated as 9x6: refused, exit 1, nothing written.
  const std::string wrong = (dir.path() / "wrong.yml").string();
  r = RunCtl("127.0.0.1:1", {"calibrate-intrinsics", "--squares", "9x6", "--frames",
                             views, "--out", wrong});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("INVALID_ARGUMENT: the views do not calibrate: RMS"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("wrong.yml not written"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(wrong));

  // --fix-k3: k3 is 0 in the file.
  json held = Make({"calibrate-intrinsics", "--frames", views, "--out", out, "--fix-k3"});
  EXPECT_LT(held["rms_px"].get<double>(), 0.5);
  auto k3_held = vision::ReadIntrinsicsYaml(out);
  ASSERT_TRUE(k3_held.ok()) << k3_held.status().ToString();
  EXPECT_EQ(k3_held->Coefficient(4), 0);
  EXPECT_EQ(held["std_dev"]["distortion"][4], 0);  // held, not fitted
  for (const json& w : held["warnings"])
    EXPECT_EQ(w.get<std::string>().find("k3"), std::string::npos) << w;
}

// The case issue 38 reported: 12 views of a camera of k2 0.05 and k3 0 fitted k3 1.285
// and k2 -0.126 without a word. Both are warned about now, in the text and the JSON,
// naming --fix-k3; with --fix-k3 nothing is said about k3.
TEST(Printables, CalibrateIntrinsicsWarnsOfTermsTheViewsDoNotDetermine) {
  testing::TempDir dir;
  const Intrinsics truth{905, 900, 652.5, 351.5, {-0.12, 0.05, 0, 0, 0}, 1280, 720};
  const std::string truth_file = (dir.path() / "truth.yml").string();
  std::ofstream(truth_file) << vision::IntrinsicsToYaml(truth);
  const std::string views = (dir.path() / "views").string();
  const std::string cmd = std::string(LUXPOSE_RIG_BIN) + " --out " + views +
                          " --board-views 12 --intrinsics " + truth_file + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string out = (dir.path() / "cam.yml").string();

  json j = Make({"calibrate-intrinsics", "--frames", views, "--out", out});
  EXPECT_NEAR(j["intrinsics"]["distortion"][4].get<double>(), 1.285, 0.01);
  EXPECT_NEAR(j["std_dev"]["distortion"][4].get<double>(), 1.437, 0.01);
  ASSERT_EQ(j["warnings"].size(), 2u) << j["warnings"];
  const std::string k3 = j["warnings"][1];
  EXPECT_EQ(k3.rfind("k3 1.28508 (standard deviation 1.43676) is not determined", 0), 0u)
      << k3;
  EXPECT_NE(k3.find("--fix-k3"), std::string::npos) << k3;
  EXPECT_EQ(j["warnings"][0].get<std::string>().rfind("k2 -0.125792", 0), 0u);

  testing::CommandResult r =
      RunCtl("127.0.0.1:1", {"calibrate-intrinsics", "--frames", views, "--out", out});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1.28508 (±1.43676)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nwarning: " + k3 + "\n"), std::string::npos) << r.out;

  json held = Make({"calibrate-intrinsics", "--frames", views, "--out", out, "--fix-k3"});
  for (const json& w : held["warnings"])
    EXPECT_EQ(w.get<std::string>().find("k3"), std::string::npos) << w;
  r = RunCtl("127.0.0.1:1",
             {"calibrate-intrinsics", "--frames", views, "--out", out, "--fix-k3"});
  EXPECT_NE(r.out.find(" 0.00000 (held)\n"), std::string::npos) << r.out;
}

// Views through a fisheye lens (the rig renders them from a camera file that says so):
// --fisheye writes the fisheye model's 4 terms and says so in the file.
TEST(Printables, CalibrateIntrinsicsOfAFisheyeCamera) {
  testing::TempDir dir;
  Intrinsics truth{320, 320, 640, 360, {-0.02, 0.01, -0.004, 0.001}, 1280, 720};
  truth.model = DistortionModel::kFisheye;
  const std::string truth_file = (dir.path() / "fisheye.yml").string();
  std::ofstream(truth_file) << vision::IntrinsicsToYaml(truth);
  const std::string views = (dir.path() / "views").string();
  const std::string cmd = std::string(LUXPOSE_RIG_BIN) + " --out " + views +
                          " --board-views 10 --intrinsics " + truth_file + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string out = (dir.path() / "cam.yml").string();
  json j = Make({"calibrate-intrinsics", "--frames", views, "--out", out, "--fisheye"});
  EXPECT_LT(j["rms_px"].get<double>(), 0.5);
  EXPECT_EQ(j["intrinsics"]["distortion_model"], "fisheye");
  EXPECT_NEAR(j["intrinsics"]["fx"].get<double>(), 320, 3.2);
  auto written = vision::ReadIntrinsicsYaml(out);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_EQ(written->model, DistortionModel::kFisheye);
  EXPECT_EQ(written->distortion.size(), 4u);
  EXPECT_NEAR(written->Coefficient(0), truth.Coefficient(0), 0.03);

  testing::CommandResult r = RunCtl("127.0.0.1:1", {"calibrate-intrinsics", "--frames",
                                                    views, "--out", out, "--fisheye"});
  EXPECT_NE(r.out.find("distortion (fisheye) k1 k2 k3 k4: "), std::string::npos) << r.out;
  EXPECT_TRUE(j["std_dev"].is_null());  // cv::fisheye::calibrate gives none
  EXPECT_EQ(j["warnings"], json::array());
  r = RunCtl("127.0.0.1:1", {"calibrate-intrinsics", "--frames", views, "--out", out,
                             "--fisheye", "--rational"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("one lens model at a time"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace luxpose
