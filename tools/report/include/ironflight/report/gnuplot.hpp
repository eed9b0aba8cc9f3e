// The reports' shared plotting and page helpers: gnuplot (gnuplot-nox) run as
// a child process on a generated script, one PNG per plot, base64 for the
// images embedded in a self-contained HTML page, and the page written as
// report.html. Used by the flight report (flight_report.hpp) and the campaign
// report (campaign_report.hpp); HTML text is escaped with config::escapeMarkup
// (ironflight/config/markup.hpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace ironflight::report {

struct ReportError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Standard base64 (RFC 4648, with padding).
std::string base64(const std::vector<std::uint8_t>& bytes);

// `s` as a double-quoted gnuplot string (" and \ escaped).
std::string gnuplotQuoted(const std::string& s);

// Runs argv (searched in PATH) with stdout and stderr into `log`; its exit
// code (127: could not be started, -1: killed by a signal).
int runProcess(const std::vector<std::string>& argv, const std::filesystem::path& log);

// The whole content of a file ("" when it cannot be read).
std::string readFileBytes(const std::filesystem::path& file);

// `png` (a file gnuplot wrote) as an <img> data URI; throws ReportError when it is empty or missing.
std::string pngDataUri(const std::filesystem::path& png);

// Draws PNGs in `dir` with gnuplot: the pngcairo terminal, else png (picked on first use).
struct Plotter {
  std::filesystem::path dir;
  std::string gnuplot = "gnuplot";
  std::string terminal;  // "pngcairo" or "png"; empty: picked by the first draw()
  int width = 1200, height = 800;

  // The first terminal of pngcairo, png that this gnuplot has; throws ReportError
  // when gnuplot cannot be run ("install gnuplot-nox") or has neither.
  std::string pickTerminal();
  // Runs one script that draws dir/<name>.png; `body` follows the terminal setup
  // (noenhanced text, grid, key outside right top). Returns the PNG's path;
  // throws ReportError with gnuplot's output when gnuplot fails.
  std::filesystem::path draw(const std::string& name, const std::string& body);
};

// A gnuplot script body that draws an empty panel saying `what` (a plot without data).
std::string gnuplotNoData(const std::string& what);

// Ends `page` (the HTML up to the body's last element) with </body></html> and writes it as dir/report.html; returns
// that file's path. Throws ReportError when it cannot be written.
std::string writeReportHtml(const std::filesystem::path& dir, const std::string& page);

}  // namespace ironflight::report
