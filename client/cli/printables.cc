// make-marker, make-board: images an operator prints, at their true size for a given
// dpi. Local: no server is called.
#include <filesystem>
#include <fstream>

#include "client/cli/commands.h"
#include "client/text_output.h"
#include "vision/board_image.h"
#include "vision/png_dpi.h"
#include "vision/print_pdf.h"

namespace luxpose::cli {
namespace {

struct PrintOptions {
  std::string out;
  double dpi = 300;
  // make-marker
  std::string dictionary = "DICT_6X6_250";
  int id = 0;
  double side_mm = 40;
  // make-board
  vision::BoardSpec board;
  std::string squares = "7x5";
  std::string page = "a4";
};

bool IsPdf(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".pdf" || ext == ".PDF";
}

// The file's bytes: a PNG that carries its dpi (pHYs), or for a .pdf file a page of
// `o.page` with the image at its true size in the middle (`j` gets the page's size).
Result<std::string> Encode(const cv::Mat& image, const PrintOptions& o,
                           nlohmann::json& j) {
  if (!IsPdf(o.out)) return vision::EncodePngWithDpi(image, o.dpi);
  LUXPOSE_ASSIGN_OR_RETURN(vision::Page page, vision::FindPage(o.page));
  vision::PdfPlacement placed;
  LUXPOSE_ASSIGN_OR_RETURN(std::string pdf,
                           vision::EncodePdfPage(image, o.dpi, page, &placed));
  j["page"] = page.name;
  j["page_width_mm"] = placed.page_width_mm;
  j["page_height_mm"] = placed.page_height_mm;
  return pdf;
}

// What was written, on a page or as a PNG, with what it measures.
void PrintWritten(const PrintOptions& o, const cv::Mat& image, const std::string& what,
                  const nlohmann::json& j) {
  const double width_mm = j["width_mm"], height_mm = j["height_mm"];
  if (IsPdf(o.out)) {
    Print(
        "wrote {}: {}, {:.2f} x {:.2f} mm in the middle of the {} page ({:g} x {:g} mm); "
        "print it at 100% (actual size)\n",
        o.out, what, width_mm, height_mm, o.page, j["page_width_mm"].get<double>(),
        j["page_height_mm"].get<double>());
    return;
  }
  Print(
      "wrote {}: {}, {}x{} px at {:g} dpi (written into the PNG); print with no scaling: "
      "{:.2f} x {:.2f} mm\n",
      o.out, what, image.cols, image.rows, o.dpi, width_mm, height_mm);
}

// Writes `image` as a PNG or PDF at its true size, and says what it measures.
// `printed`: the JSON fields of the true sizes of what was drawn.
int Write(const Globals& g, const cv::Mat& image, const PrintOptions& o,
          const std::string& what, const nlohmann::json& printed) {
  nlohmann::json j = {{"file", o.out},
                      {"what", what},
                      {"format", IsPdf(o.out) ? "pdf" : "png"},
                      {"width_px", image.cols},
                      {"height_px", image.rows},
                      {"dpi", o.dpi},
                      {"width_mm", image.cols / vision::PxPerMm(o.dpi)},
                      {"height_mm", image.rows / vision::PxPerMm(o.dpi)}};
  auto bytes = Encode(image, o, j);
  if (!bytes.ok()) return Fail(bytes.status());
  std::ofstream file(o.out, std::ios::binary | std::ios::trunc);
  file << *bytes;
  if (!file.flush()) return Fail(InvalidArgument("cannot write " + o.out));
  return Emit(g, j, printed, [&] { PrintWritten(o, image, what, j); });
}

int MakeMarker(const Globals& g, const PrintOptions& o) {
  auto image = vision::DrawPrintableMarker(o.dictionary, o.id, o.side_mm, o.dpi);
  if (!image.ok()) return Fail(image.status());
  const double border = *vision::PrintedBorderMm(o.dictionary, o.side_mm, o.dpi);
  return Write(g, *image, o,
               fmt::format("{} marker {}, {:.2f} mm border (asked {:g}: cells are whole "
                           "pixels) with a one-cell quiet zone",
                           o.dictionary, o.id, border, o.side_mm),
               {{"border_mm", border}});
}

int MakeBoard(const Globals& g, PrintOptions o) {
  if (Status s = vision::ParseSquares(o.squares, o.board); !s.ok()) return Fail(s);
  if (Status s = vision::CheckBoard(o.board); !s.ok()) return Fail(s);
  auto page = vision::FindPage(o.page);
  if (!page.ok()) return Fail(page.status());
  if (Status s = vision::CheckFitsOnPage(o.board, *page); !s.ok()) return Fail(s);
  auto image = vision::DrawBoard(o.board, o.dpi);
  if (!image.ok()) return Fail(image.status());
  const double square = vision::PrintedSquareMm(o.board, o.dpi);
  std::string what = fmt::format("{} {}x{}, {:.2f} mm squares", o.board.kind,
                                 o.board.squares_x, o.board.squares_y, square);
  if (o.board.kind == "charuco")
    what +=
        fmt::format(", {:.2f} mm {} markers",
                    square * o.board.marker_mm / o.board.square_mm, o.board.dictionary);
  what += ", fits " + page->name;
  return Write(g, *image, o, what, {{"square_mm", square}, {"page", page->name}});
}

}  // namespace

void AddPrintCommands(CLI::App& app, Globals& g) {
  auto o = std::make_shared<PrintOptions>();
  auto* marker = app.add_subcommand("make-marker", "write a printable marker image");
  marker->add_option("--dictionary", o->dictionary)->capture_default_str();
  marker->add_option("--id", o->id)->capture_default_str();
  marker->add_option("--mm", o->side_mm, "side of the marker's border square")
      ->capture_default_str();
  marker->add_option("--dpi", o->dpi)->capture_default_str();
  marker->add_option("--page", o->page, "a4, letter or a3: the page of a .pdf --out")
      ->capture_default_str();
  marker->add_option("--out", o->out, "PNG file, or PDF (a page, at true size)")
      ->required();
  OnParsed(marker, g, [&g, o](Client&) { return MakeMarker(g, *o); });

  auto* board = app.add_subcommand("make-board", "write a printable calibration board");
  board->add_option("--board", o->board.kind, "charuco or chessboard")
      ->capture_default_str();
  board->add_option("--squares", o->squares, "COLSxROWS")->capture_default_str();
  board->add_option("--square-mm", o->board.square_mm)->capture_default_str();
  board->add_option("--marker-mm", o->board.marker_mm, "ChArUco only")
      ->capture_default_str();
  board->add_option("--dictionary", o->board.dictionary, "ChArUco only")
      ->capture_default_str();
  board->add_option("--dpi", o->dpi)->capture_default_str();
  board
      ->add_option("--page", o->page,
                   "a4, letter or a3: the board must fit it, upright or turned")
      ->capture_default_str();
  board->add_option("--out", o->out, "PNG file, or PDF (a page, at true size)")
      ->required();
  OnParsed(board, g, [&g, o](Client&) { return MakeBoard(g, *o); });
}

}  // namespace luxpose::cli
