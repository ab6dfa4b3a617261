// Printable calibration boards: what an operator prints to calibrate a camera's
// intrinsics with, drawn at a given resolution so that it prints at its true size.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "common/status.h"

namespace luxpose::vision {

struct BoardSpec {
  std::string kind = "charuco";  // "charuco" or "chessboard"
  int squares_x = 7, squares_y = 5;
  double square_mm = 40;
  double marker_mm = 30;                    // ChArUco only
  std::string dictionary = "DICT_6X6_250";  // ChArUco only: an OpenCV ArUco dictionary
};

// INVALID_ARGUMENT naming what is wrong: an unknown kind, fewer than 3 or more than 100
// squares a side, a square outside 1..1000 mm, a marker not smaller than its square, a
// dictionary that is not an OpenCV ArUco one or has too few markers for the board.
Status CheckBoard(const BoardSpec& board);

// Sets squares_x and squares_y from "COLSxROWS" (e.g. 7x5: squares, not inner
// corners); INVALID_ARGUMENT for other text.
Status ParseSquares(const std::string& text, BoardSpec& board);

// Millimetres to pixels at `dpi`.
double PxPerMm(double dpi);

// The board, 8-bit gray, with a white margin of one square, at `dpi` (72 to 2400).
Result<cv::Mat> DrawBoard(const BoardSpec& board, double dpi);

// One marker with a white quiet zone of one cell, its border `side_mm` wide at `dpi`.
Result<cv::Mat> DrawPrintableMarker(const std::string& dictionary, int id, double side_mm,
                                    double dpi);

// What a drawing really measures printed at `dpi`: its cells and squares are whole
// pixels, so a 40 mm DICT_4X4_50 border at 300 dpi is 40.13 mm (79 px cells of 6.688 mm).
double PrintedSquareMm(const BoardSpec& board, double dpi);
Result<double> PrintedBorderMm(const std::string& dictionary, double side_mm, double dpi);

// A sheet of paper, portrait.
struct Page {
  std::string name;
  double width_mm = 0, height_mm = 0;
};

// "a4" (210 x 297 mm), "letter" (215.9 x 279.4), "a3" (297 x 420); INVALID_ARGUMENT
// naming those for another.
Result<Page> FindPage(const std::string& name);

// INVALID_ARGUMENT unless the board with its one-square margin fits `page` upright or
// turned, naming its size and the largest square (to 0.1 mm) that would fit.
Status CheckFitsOnPage(const BoardSpec& board, const Page& page);

}  // namespace luxpose::vision
