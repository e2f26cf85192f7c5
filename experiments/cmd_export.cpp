// `moretree export figures --db FILE --out DIR` and `moretree export notebook --db FILE --out
// report.ipynb`: a study's figures (actions and time per case as in Fig. 6 and 7, actions
// against budget for each data size as in Fig. 8, planning time and batch size against
// threads) as PNG and SVG drawn by gnuplot with the CSV behind each, and a Jupyter notebook
// holding the tables, the figures, and code that redraws them with pandas and matplotlib.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/study.h"
#include "experiments/tables.h"
#include "notebooks_export/export.h"

namespace experiments {

namespace {

namespace fs = std::filesystem;

std::string seriesLabel(const std::string& method, const std::string& budget, const std::string& data) {
  std::string m = method == "mcts" ? "MCTS" : method == "more" ? "MORE" : method == "ppn" ? "PPN" : method;
  if (method != "ppn" && budget != "-") m += "-" + budget;
  if (data != "-" && !data.empty()) m += " (" + data + ")";
  return m;
}

/// A 95% interval's half width for an error bar: none below 3 trials (with 2 the Student t of
/// 12.7 makes bars that say nothing and hide the means).
double bar(const Interval& i) { return i.n >= 3 ? i.half : std::nan(""); }

/// The study's figures (only those its episodes can fill).
std::vector<nbexport::Figure> studyFigures(const std::vector<EpisodeRow>& eps) {
  std::vector<nbexport::Figure> figs;
  // Fig. 6 and 7: per case, one series per method-budget-data.
  {
    const auto g = summarize(eps, {"method", "budget", "data", "case"});
    std::set<std::string> names;
    for (const auto& s : g) names.insert(s.key[3]);
    const std::vector<std::string> cases(names.begin(), names.end());
    std::map<std::string, size_t> index;
    for (size_t i = 0; i < cases.size(); ++i) index[cases[i]] = i;
    nbexport::Figure a{"fig6_actions_per_case", "Actions per case (Fig. 6)", "case", "actions per retrieval", cases, false, {}};
    nbexport::Figure t{"fig7_time_per_case", "Time per case (Fig. 7)", "case", "planning + execution time per case (s)", cases, false, {}};
    std::map<std::string, size_t> at;
    for (const auto& s : g) {
      const std::string name = seriesLabel(s.key[0], s.key[1], s.key[2]);
      if (!at.count(name)) {
        at[name] = a.series.size();
        a.series.push_back({name, {}, {}, {}});
        t.series.push_back({name, {}, {}, {}});
      }
      const size_t k = at[name];
      const double x = static_cast<double>(index[s.key[3]]);
      a.series[k].x.push_back(x), a.series[k].y.push_back(s.actions.mean), a.series[k].err.push_back(bar(s.actions));
      t.series[k].x.push_back(x), t.series[k].y.push_back(s.time_s.mean), t.series[k].err.push_back(bar(s.time_s));
    }
    figs.push_back(a);
    figs.push_back(t);
  }
  // Fig. 8: actions against budget, one series per method and data size (and case set, where the
  // study holds several: Table II's simple cases are not Fig. 8's).
  {
    const auto g = summarize(eps, {"set", "method", "data", "budget"});
    std::set<std::string> sets;
    for (const auto& s : g) sets.insert(s.key[0]);
    nbexport::Figure f{"fig8_actions_vs_budget", "Actions against budget (Fig. 8)", "budget (rollouts per decision)",
                       "actions per retrieval", {}, true, {}};
    std::map<std::string, size_t> at;
    for (const auto& s : g) {
      if (s.key[1] == "ppn") continue;
      const std::string name = seriesLabel(s.key[1], "-", s.key[2]) + (sets.size() > 1 ? ", " + s.key[0] : "");
      if (!at.count(name)) at[name] = f.series.size(), f.series.push_back({name, {}, {}, {}});
      auto& se = f.series[at[name]];
      se.x.push_back(std::stod(s.key[3])), se.y.push_back(s.actions.mean), se.err.push_back(bar(s.actions));
    }
    if (!f.series.empty()) figs.push_back(f);
  }
  // Throughput: planning time per decision and mean batch against threads.
  {
    struct Acc {
      double plan = 0, batch = 0;
      long long steps = 0, n = 0;
    };
    std::map<std::string, std::map<int, Acc>> acc;
    for (const EpisodeRow& e : eps) {
      Acc& a = acc[seriesLabel(e.key.method, e.key.method == "ppn" ? "-" : std::to_string(e.key.budget), e.key.data_size)][e.key.threads];
      a.plan += e.planning_s;
      a.steps += std::max(1, e.actions);
      a.batch += e.mean_batch;
      ++a.n;
    }
    nbexport::Figure p{"throughput_planning_vs_threads", "Planning time per decision against tree threads", "tree threads",
                       "planning time per decision (s)", {}, true, {}};
    nbexport::Figure b{"throughput_batch_vs_threads", "Mean batch size against tree threads", "tree threads",
                       "mean states per forward pass", {}, true, {}};
    for (const auto& [name, by_threads] : acc) {
      nbexport::Series sp{name, {}, {}, {}}, sb{name, {}, {}, {}};
      for (const auto& [t, a] : by_threads) {
        sp.x.push_back(t), sp.y.push_back(a.plan / a.steps);
        sb.x.push_back(t), sb.y.push_back(a.batch / a.n);
      }
      p.series.push_back(sp);
      b.series.push_back(sb);
    }
    figs.push_back(p);
    figs.push_back(b);
  }
  return figs;
}

// Each figure into `out` (PNG, SVG, CSV, gnuplot script), a line per figure.
void writeFigures(const std::vector<nbexport::Figure>& figs, const std::string& out, const std::string& gnuplot) {
  for (const nbexport::Figure& f : figs) {
    nbexport::writeFigure(f, out, gnuplot);
    std::printf("%s/%s.png, .svg, .csv, .gp\n", out.c_str(), f.id.c_str());
  }
}

std::vector<EpisodeRow> openStudy(const cxxopts::ParseResult& args) {
  const std::string path = requireExistingFile(args, "db");
  std::vector<EpisodeRow> eps = StudyDb(path).episodes(true);
  if (eps.empty()) throw std::invalid_argument("--db " + path + ": the study holds no episodes");
  return eps;
}

int exportFigures(int argc, char** argv) {
  cxxopts::Options opts("moretree export figures",
                        "A study's figures as PNG and SVG (gnuplot) with the CSV and gnuplot script behind each");
  opts.add_options()("db", "the study database", cxxopts::value<std::string>())
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/figures"))
      ("gnuplot", "the gnuplot program", cxxopts::value<std::string>()->default_value("gnuplot"));
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const std::vector<EpisodeRow> eps = openStudy(args);
  const std::string out = args["out"].as<std::string>();
  writeFigures(studyFigures(eps), out, args["gnuplot"].as<std::string>());
  return 0;
}

int exportNotebook(int argc, char** argv) {
  cxxopts::Options opts("moretree export notebook",
                        "A Jupyter notebook (nbformat 4) of a study: the tables, the figures as embedded "
                        "PNG, and code cells that reload the CSVs with pandas and redraw each figure");
  opts.add_options()("db", "the study database", cxxopts::value<std::string>())
      ("out", "the notebook; its data goes to a folder beside it (NAME_data/)",
       cxxopts::value<std::string>()->default_value("runs/report.ipynb"))
      ("gnuplot", "the gnuplot program", cxxopts::value<std::string>()->default_value("gnuplot"));
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const std::vector<EpisodeRow> eps = openStudy(args);
  const fs::path nb = args["out"].as<std::string>();
  const std::string data_rel = nb.stem().string() + "_data";
  const fs::path data = nb.parent_path() / data_rel;
  fs::create_directories(data);
  const std::vector<std::string>& main_group = defaultGroup();
  const std::vector<std::string> case_group = {"method", "budget", "data", "case"};
  std::vector<std::string> sections;
  sections.push_back("Study `" + args["db"].as<std::string>() + "`: " + std::to_string(eps.size()) +
                     " episodes. Made by `" + commandLine("export notebook", argc, argv) + "`.");
  sections.push_back("## Summary\n\nActions per case, time per case, planning time, completion and grasp success "
                     "(means over trials with 95% intervals; the paper's rows where the study holds its cases).\n\n" +
                     formatTable(summarize(eps, main_group), main_group, "md"));
  sections.push_back("## Per case (Fig. 6 and 7)\n\n" + formatTable(summarize(eps, case_group), case_group, "md", false));
  sections.push_back("## Failed grasps, and where the target was not retrieved\n\nEach failed grasp by its outcome "
                     "in the executing world (retried ones too), with the max R GPN gave the state it grasped in (not "
                     "recorded by version-1 studies), and how the episodes that did not retrieve the target ended.\n\n" +
                     formatFailures(summarizeFailures(eps, main_group), main_group, "md"));
  std::vector<nbexport::NotebookFigure> figs;
  for (const nbexport::Figure& f : studyFigures(eps)) {
    nbexport::writeFigure(f, data.string(), args["gnuplot"].as<std::string>());
    figs.push_back({f, (data / (f.id + ".png")).string(), data_rel + "/" + f.id + ".csv"});
  }
  writeText(nb.string(), nbexport::notebookJson("moretree study report", sections, figs));
  std::printf("export notebook: %s (%zu figures; data in %s)\n", nb.string().c_str(), figs.size(), data.string().c_str());
  return 0;
}

// The loss curve of `train ppn --curve FILE` (stage,epoch,train_loss,val_loss,val_mae,val_top1,
// lr,seconds): one row per epoch, numbered on across the stages.
struct CurveRow {
  int stage = 0;
  double train_loss = 0, val_loss = 0, val_mae = 0, val_top1 = 0;
};

std::vector<std::string> splitCommas(const std::string& line) {
  std::vector<std::string> f;
  std::string field;
  for (std::stringstream ss(line); std::getline(ss, field, ',');) f.push_back(field);
  return f;
}

std::vector<CurveRow> readCurve(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--csv " + path + ": no such file");
  const std::vector<std::string> want = {"stage", "epoch", "train_loss", "val_loss", "val_mae", "val_top1"};
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = splitCommas(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
  for (const std::string& w : want)
    if (!col.count(w)) throw std::invalid_argument(path + ":1: no column '" + w + "' (a `train ppn --curve` CSV?)");
  std::vector<CurveRow> rows;
  for (int ln = 2; std::getline(in, line); ++ln) {
    if (line.empty()) continue;
    const std::vector<std::string> f = splitCommas(line);
    if (f.size() != head.size())
      throw std::invalid_argument(path + ":" + std::to_string(ln) + ": " + std::to_string(f.size()) + " fields, the header has " +
                                  std::to_string(head.size()));
    auto num = [&](const std::string& name) {
      const std::string& v = f[col.at(name)];
      size_t used = 0;
      double d = 0;
      try {
        d = std::stod(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != v.size())
        throw std::invalid_argument(path + ":" + std::to_string(ln) + ": " + name + " '" + v + "' is not a number");
      return d;
    };
    CurveRow r;
    r.stage = static_cast<int>(num("stage"));
    r.train_loss = num("train_loss"), r.val_loss = num("val_loss"), r.val_mae = num("val_mae"), r.val_top1 = num("val_top1");
    rows.push_back(r);
  }
  if (rows.empty()) throw std::invalid_argument(path + ": no epochs in the curve");
  return rows;
}

// Two figures: the training and held-out loss, and the held-out errors (mean |value - Q| and
// the share of states whose best push is the tree's), against the epoch, a series per stage.
std::vector<nbexport::Figure> curveFigures(const std::vector<CurveRow>& rows, const std::string& stem) {
  nbexport::Figure loss{stem + "_loss", "PPN training: loss per epoch", "epoch", "loss", {}, false, {}};
  nbexport::Figure val{stem + "_validation", "PPN training: held-out scenes", "epoch", "value", {}, false, {}};
  std::map<int, std::array<nbexport::Series, 4>> by_stage;
  for (size_t i = 0; i < rows.size(); ++i) {
    const CurveRow& r = rows[i];
    auto& s = by_stage[r.stage];
    const std::string st = "stage " + std::to_string(r.stage);
    const char* names[4] = {": training loss", ": held-out loss", ": held-out mean |value - Q|", ": held-out best push = tree's"};
    const double ys[4] = {r.train_loss, r.val_loss, r.val_mae, r.val_top1};
    for (int k = 0; k < 4; ++k) {
      s[k].name = st + names[k];
      s[k].x.push_back(static_cast<double>(i + 1));
      s[k].y.push_back(ys[k]);
    }
  }
  for (auto& [stage, s] : by_stage) {
    loss.series.push_back(s[0]), loss.series.push_back(s[1]);
    val.series.push_back(s[2]), val.series.push_back(s[3]);
  }
  return {loss, val};
}

int exportCurve(int argc, char** argv) {
  cxxopts::Options opts("moretree export curve",
                        "The loss curve of `train ppn --curve` as figures: PNG and SVG (gnuplot) with the CSV and "
                        "gnuplot script behind each");
  opts.add_options()("csv", "the curve written by train ppn --curve", cxxopts::value<std::string>())
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/figures"))
      ("gnuplot", "the gnuplot program", cxxopts::value<std::string>()->default_value("gnuplot"));
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const std::string path = requireExistingFile(args, "csv");
  const std::vector<CurveRow> rows = readCurve(path);
  const std::string out = args["out"].as<std::string>();
  writeFigures(curveFigures(rows, fs::path(path).stem().string()), out, args["gnuplot"].as<std::string>());
  std::printf("export curve: %zu epochs from %s\n", rows.size(), path.c_str());
  return 0;
}

}  // namespace

int runExport(int argc, char** argv) {
  return dispatchVerbs("export",
                       {{"notebook", "a study as a Jupyter notebook: tables, figures, code", exportNotebook},
                        {"figures", "a study's figures: PNG, SVG, CSV and gnuplot scripts", exportFigures},
                        {"curve", "a training curve (train ppn --curve) as figures", exportCurve}},
                       argc, argv);
}

}  // namespace experiments
