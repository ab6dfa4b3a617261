#include "vision/board_image.h"

#include <cmath>
#include <cstdio>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "common/text.h"
#include "vision/dictionary.h"
#include "vision/marker_image.h"

namespace luxpose::vision {
namespace {

Status CheckDpi(double dpi) {
  if (!(dpi >= 72 && dpi <= 2400))
    return InvalidArgument("dpi " + std::to_string(dpi) +
                           " is not accepted; accepted: 72 to 2400");
  return Status::Ok();
}

cv::Mat Chessboard(const BoardSpec& b, int square_px) {
  cv::Mat out((b.squares_y + 2) * square_px, (b.squares_x + 2) * square_px, CV_8UC1,
              cv::Scalar(255));
  for (int r = 0; r < b.squares_y; ++r) {
    for (int c = 0; c < b.squares_x; ++c) {
      if ((r + c) % 2) continue;
      out(cv::Rect((c + 1) * square_px, (r + 1) * square_px, square_px, square_px)) = 0;
    }
  }
  return out;
}

}  // namespace

double PxPerMm(double dpi) { return dpi / 25.4; }

namespace {

int SquarePx(double square_mm, double dpi) {
  return static_cast<int>(std::lround(square_mm * PxPerMm(dpi)));
}

int CellPx(const Dictionary& d, double side_mm, double dpi) {
  return std::max(1,
                  static_cast<int>(std::lround(side_mm / d.border_cells * PxPerMm(dpi))));
}

}  // namespace

double PrintedSquareMm(const BoardSpec& board, double dpi) {
  return SquarePx(board.square_mm, dpi) / PxPerMm(dpi);
}

Result<double> PrintedBorderMm(const std::string& dictionary, double side_mm,
                               double dpi) {
  LUXPOSE_ASSIGN_OR_RETURN(Dictionary d, FindDictionary(dictionary));
  return CellPx(d, side_mm, dpi) * d.border_cells / PxPerMm(dpi);
}

Result<Page> FindPage(const std::string& name) {
  for (const Page& p :
       {Page{"a4", 210, 297}, Page{"letter", 215.9, 279.4}, Page{"a3", 297, 420}}) {
    if (p.name == name) return p;
  }
  return InvalidArgument("page '" + name.substr(0, 16) +
                         "' is not one of a4, letter, a3");
}

Status CheckFitsOnPage(const BoardSpec& b, const Page& page) {
  const double cols = b.squares_x + 2, rows = b.squares_y + 2;  // with the margin
  auto fits = [&](double w, double h) {
    return cols * b.square_mm <= w && rows * b.square_mm <= h;
  };
  if (fits(page.width_mm, page.height_mm) || fits(page.height_mm, page.width_mm)) {
    return Status::Ok();
  }
  const double largest = std::max(std::min(page.width_mm / cols, page.height_mm / rows),
                                  std::min(page.height_mm / cols, page.width_mm / rows));
  return InvalidArgument(
      "the board (" + ShowNumber(cols * b.square_mm, 5) + " x " +
      ShowNumber(rows * b.square_mm, 5) +
      " mm with its one-square margin) does not fit " + page.name + " (" +
      ShowNumber(page.width_mm, 5) + " x " + ShowNumber(page.height_mm, 5) +
      " mm); the largest square that fits is " +
      ShowNumber(std::floor(largest * 10) / 10, 5) + " mm (--square-mm" +
      (b.kind == "charuco" ? ", with a smaller --marker-mm" : "") +
      "), or a larger --page");
}

Status ParseSquares(const std::string& text, BoardSpec& board) {
  int x = 0, y = 0;
  char sep = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &x, &sep, &y, &extra) != 3 || sep != 'x') {
    return InvalidArgument("--squares " + text.substr(0, 64) +
                           " is not accepted; accepted: COLSxROWS, e.g. 7x5");
  }
  board.squares_x = x;
  board.squares_y = y;
  return Status::Ok();
}

Status CheckBoard(const BoardSpec& b) {
  if (b.kind != "charuco" && b.kind != "chessboard") {
    return InvalidArgument("board " + b.kind.substr(0, 64) +
                           " is not accepted; accepted: charuco, chessboard");
  }
  if (b.squares_x < 3 || b.squares_y < 3 || b.squares_x > 100 || b.squares_y > 100) {
    return InvalidArgument("board of " + std::to_string(b.squares_x) + "x" +
                           std::to_string(b.squares_y) +
                           " squares is not accepted; accepted: 3 to 100 each way");
  }
  if (!(b.square_mm >= 1 && b.square_mm <= 1000)) {
    return InvalidArgument("square side " + std::to_string(b.square_mm) +
                           " mm is not accepted; accepted: 1 to 1000 mm");
  }
  if (b.kind == "chessboard") return Status::Ok();
  if (!(b.marker_mm > 0 && b.marker_mm < b.square_mm)) {
    return InvalidArgument(
        "marker side " + std::to_string(b.marker_mm) +
        " mm is not accepted; accepted: above 0 and below the square's " +
        std::to_string(b.square_mm) + " mm");
  }
  LUXPOSE_ASSIGN_OR_RETURN(int id, DictionaryId(b.dictionary));
  (void)id;
  LUXPOSE_ASSIGN_OR_RETURN(int size, DictionarySize(b.dictionary));
  int needed = b.squares_x * b.squares_y / 2;
  if (size < needed) {
    return InvalidArgument(b.dictionary + " has " + std::to_string(size) +
                           " markers; a board of " + std::to_string(b.squares_x) + "x" +
                           std::to_string(b.squares_y) + " squares needs " +
                           std::to_string(needed));
  }
  return Status::Ok();
}

Result<cv::Mat> DrawBoard(const BoardSpec& b, double dpi) {
  LUXPOSE_RETURN_IF_ERROR(CheckBoard(b));
  LUXPOSE_RETURN_IF_ERROR(CheckDpi(dpi));
  const int square_px = SquarePx(b.square_mm, dpi);
  if (b.kind == "chessboard") return Chessboard(b, square_px);
  auto dict = cv::aruco::getPredefinedDictionary(*DictionaryId(b.dictionary));
  auto board = cv::aruco::CharucoBoard::create(b.squares_x, b.squares_y,
                                               static_cast<float>(b.square_mm),
                                               static_cast<float>(b.marker_mm), dict);
  cv::Mat out;
  board->draw(cv::Size((b.squares_x + 2) * square_px, (b.squares_y + 2) * square_px), out,
              square_px, 1);
  return out;
}

Result<cv::Mat> DrawPrintableMarker(const std::string& dictionary, int id, double side_mm,
                                    double dpi) {
  LUXPOSE_RETURN_IF_ERROR(CheckDpi(dpi));
  if (!(side_mm >= 5 && side_mm <= 2000)) {
    return InvalidArgument("marker side " + ShowNumber(side_mm, 6) +
                           " mm is not accepted; accepted: 5 to 2000 mm");
  }
  LUXPOSE_ASSIGN_OR_RETURN(Dictionary d, FindDictionary(dictionary));
  const int cell_px = CellPx(d, side_mm, dpi);
  LUXPOSE_ASSIGN_OR_RETURN(cv::Mat marker, DrawMarkerImage(d, id, cell_px));
  cv::Mat out;
  cv::copyMakeBorder(marker, out, cell_px, cell_px, cell_px, cell_px, cv::BORDER_CONSTANT,
                     255);
  return out;
}

}  // namespace luxpose::vision
