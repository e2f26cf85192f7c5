// Figures and notebooks from tables of numbers: each figure is written as the CSV behind it,
// a gnuplot script, and the PNG and SVG gnuplot draws from it; a notebook (nbformat 4) embeds
// the tables, the PNGs, and code cells that reload the CSVs with pandas and redraw each figure
// with matplotlib. Plain data in, files out: nothing here knows about studies.
#pragma once

#include <string>
#include <vector>

namespace nbexport {

struct Series {
  std::string name;
  std::vector<double> x, y, err;  ///< err: half widths (empty: none)
};

struct Figure {
  std::string id;      ///< file stem, e.g. fig8_actions_vs_budget
  std::string title, xlabel, ylabel;
  std::vector<std::string> xticks;  ///< labels of x = 0, 1, ... (categorical axes); empty: numeric x
  bool logx = false;
  std::vector<Series> series;
};

/// Writes DIR/id.csv (series,x,xtick,y,err), DIR/id.gp and, with gnuplot, DIR/id.png and
/// DIR/id.svg. Throws with the command and its output when gnuplot fails or is missing.
void writeFigure(const Figure& f, const std::string& dir, const std::string& gnuplot = "gnuplot");

/// The CSV behind a figure (the format the notebook's code reads).
std::string figureCsv(const Figure& f);

struct NotebookFigure {
  Figure figure;
  std::string png_path;  ///< embedded as a cell attachment
  std::string csv_rel;   ///< the CSV, relative to the notebook
};

/// A notebook: a title cell, markdown sections (tables), then per figure its embedded PNG and a
/// code cell that redraws it from its CSV with pandas and matplotlib.
std::string notebookJson(const std::string& title, const std::vector<std::string>& markdown_sections,
                         const std::vector<NotebookFigure>& figures);

/// Base64 of bytes (for attachments).
std::string base64(const std::string& bytes);

}  // namespace nbexport
