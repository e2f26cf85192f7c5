#include "notebooks_export/export.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace nbexport {

namespace {

using nlohmann::json;

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string num(double v) {
  if (std::isnan(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error(path + ": cannot be written");
}

std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot be read");
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::string tick(const Figure& f, double x) {
  const long i = std::lround(x);
  return !f.xticks.empty() && i >= 0 && i < static_cast<long>(f.xticks.size()) ? f.xticks[i] : "";
}

json lines(const std::string& text) {
  json out = json::array();
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> all;
  while (std::getline(in, line)) all.push_back(line);
  for (size_t i = 0; i < all.size(); ++i) out.push_back(all[i] + (i + 1 < all.size() ? "\n" : ""));
  return out;
}

}  // namespace

std::string figureCsv(const Figure& f) {
  std::ostringstream o;
  o << "series,x,xtick,y,err\n";
  for (const Series& s : f.series)
    for (size_t i = 0; i < s.x.size(); ++i)
      o << csvField(s.name) << "," << num(s.x[i]) << "," << csvField(tick(f, s.x[i])) << "," << num(s.y[i]) << ","
        << (i < s.err.size() ? num(s.err[i]) : "") << "\n";
  return o.str();
}

void writeFigure(const Figure& f, const std::string& dir, const std::string& gnuplot) {
  std::filesystem::create_directories(dir);
  const std::string base = (std::filesystem::path(dir) / f.id).string();
  writeFile(base + ".csv", figureCsv(f));
  std::ostringstream g;
  g << "# " << f.title << ": the data of " << f.id << ".csv (series, x, xtick, y, err)\n"
    << "set title " << quoted(f.title) << "\nset xlabel " << quoted(f.xlabel) << "\nset ylabel " << quoted(f.ylabel) << "\n"
    << "set key outside right top\nset grid ytics\nset yrange [0:*]\nset bars small\n";
  if (f.logx) g << "set logscale x 2\n";
  if (!f.xticks.empty()) {
    g << "set xrange [-0.5:" << f.xticks.size() - 0.5 << "]\nset xtics rotate by -45 (";
    for (size_t i = 0; i < f.xticks.size(); ++i) g << (i ? ", " : "") << quoted(f.xticks[i]) << " " << i;
    g << ")\n";
  } else {
    // Tics at the values measured (budgets 10, 20, 50; threads 1, 2, 4, ...).
    std::set<double> xs;
    for (const Series& s : f.series) xs.insert(s.x.begin(), s.x.end());
    g << "set offsets graph 0.05, graph 0.05, 0, 0\nset xtics (";
    bool first = true;
    for (double x : xs) g << (first ? "" : ", ") << num(x), first = false;
    g << ")\n";
  }
  for (size_t k = 0; k < f.series.size(); ++k) {
    const Series& s = f.series[k];
    g << "$s" << k << " << EOD\n";
    for (size_t i = 0; i < s.x.size(); ++i)
      if (!std::isnan(s.y[i])) g << num(s.x[i]) << " " << num(s.y[i]) << " " << (i < s.err.size() && !std::isnan(s.err[i]) ? num(s.err[i]) : "0") << "\n";
    g << "EOD\n";
  }
  std::string plot = "plot ";
  for (size_t k = 0; k < f.series.size(); ++k)
    plot += (k ? ", " : "") + std::string("$s") + std::to_string(k) + " using 1:2:3 with yerrorlines lw 2 pt 7 title " +
            quoted(f.series[k].name);
  if (f.series.empty()) plot = "plot 0 notitle";
  g << "set terminal pngcairo size 960,560 font \"sans,11\"\nset output " << quoted(f.id + ".png") << "\n" << plot << "\n"
    << "set terminal svg size 960,560 font \"sans,11\"\nset output " << quoted(f.id + ".svg") << "\nreplot\nunset output\n";
  writeFile(base + ".gp", g.str());
  // gnuplot runs in DIR, so the script's outputs land beside it.
  const std::string cmd = "cd " + quoted(dir) + " && " + gnuplot + " " + quoted(f.id + ".gp") + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + gnuplot);
  std::string out;
  char buf[1024];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int rc = pclose(p);
  if (rc != 0 || !std::filesystem::exists(base + ".png") || !std::filesystem::exists(base + ".svg"))
    throw std::runtime_error("figure " + f.id + ": `" + cmd + "` failed (is gnuplot installed? apt-get install gnuplot-nox): " + out);
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += t[v >> 18], out += t[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += '=';
  }
  return out;
}

std::string notebookJson(const std::string& title, const std::vector<std::string>& sections,
                         const std::vector<NotebookFigure>& figures) {
  int next_id = 0;
  auto id = [&] {
    char b[16];
    std::snprintf(b, sizeof b, "cell-%03d", next_id++);
    return std::string(b);
  };
  auto markdown = [&](const std::string& text) {
    return json{{"cell_type", "markdown"}, {"id", id()}, {"metadata", json::object()}, {"source", lines(text)}};
  };
  auto code = [&](const std::string& text) {
    return json{{"cell_type", "code"}, {"id", id()}, {"metadata", json::object()}, {"execution_count", nullptr},
                {"outputs", json::array()}, {"source", lines(text)}};
  };
  json cells = json::array();
  cells.push_back(markdown("# " + title));
  for (const std::string& s : sections) cells.push_back(markdown(s));
  cells.push_back(code(
      "# Redraws each figure from the CSV written beside this notebook (series, x, xtick, y, err).\n"
      "import pandas as pd\n"
      "import matplotlib.pyplot as plt\n"
      "\n"
      "def redraw(csv, title, xlabel, ylabel, logx=False):\n"
      "    d = pd.read_csv(csv, keep_default_na=False, na_values=[''])\n"
      "    fig, ax = plt.subplots(figsize=(9, 5))\n"
      "    for name, s in d.groupby('series', sort=False):\n"
      "        s = s.dropna(subset=['y'])\n"
      "        ax.errorbar(s['x'], s['y'], yerr=s['err'].fillna(0), marker='o', capsize=3, label=name)\n"
      "    ticks = d.drop_duplicates('x').dropna(subset=['xtick'])\n"
      "    if len(ticks):\n"
      "        ax.set_xticks(ticks['x'])\n"
      "        ax.set_xticklabels(ticks['xtick'], rotation=45, ha='right')\n"
      "    if logx:\n"
      "        ax.set_xscale('log', base=2)\n"
      "    ax.set_title(title)\n"
      "    ax.set_xlabel(xlabel)\n"
      "    ax.set_ylabel(ylabel)\n"
      "    ax.set_ylim(bottom=0)\n"
      "    ax.grid(True, axis='y', alpha=0.3)\n"
      "    ax.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0))\n"
      "    fig.tight_layout()\n"
      "    plt.show()\n"
      "    return d"));
  for (const NotebookFigure& nf : figures) {
    const Figure& f = nf.figure;
    const std::string att = f.id + ".png";
    json m = markdown("## " + f.title + "\n\n![" + f.title + "](attachment:" + att + ")\n\nData: `" + nf.csv_rel + "`");
    m["attachments"] = {{att, {{"image/png", base64(readFile(nf.png_path))}}}};
    cells.push_back(m);
    auto py = [](const std::string& s) {
      std::string o = "'";
      for (char c : s) o += (c == '\'' || c == '\\') ? std::string("\\") + c : std::string(1, c);
      return o + "'";
    };
    cells.push_back(code("redraw(" + py(nf.csv_rel) + ", " + py(f.title) + ", " + py(f.xlabel) + ", " + py(f.ylabel) +
                         (f.logx ? ", logx=True" : "") + ")"));
  }
  const json nb = {{"nbformat", 4},
                   {"nbformat_minor", 5},
                   {"metadata",
                    {{"kernelspec", {{"name", "python3"}, {"display_name", "Python 3"}, {"language", "python"}}},
                     {"language_info", {{"name", "python"}}}}},
                   {"cells", cells}};
  return nb.dump(1) + "\n";
}

}  // namespace nbexport
