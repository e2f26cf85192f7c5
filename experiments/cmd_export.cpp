// `moretree export figures --db FILE --out DIR` and `moretree export notebook --db FILE --out
// report.ipynb`: a study's figures (actions and time per case as in Fig. 6 and 7, actions
// against budget for each data size as in Fig. 8, planning time and batch size against
// threads) as PNG and SVG drawn by gnuplot with the CSV behind each, and a Jupyter notebook
// holding the tables, the figures, and code that redraws them with pandas and matplotlib.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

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
  // Fig. 8: actions against budget, one series per method and data size.
  {
    const auto g = summarize(eps, {"method", "data", "budget"});
    nbexport::Figure f{"fig8_actions_vs_budget", "Actions against budget (Fig. 8)", "budget (rollouts per decision)",
                       "actions per retrieval", {}, true, {}};
    std::map<std::string, size_t> at;
    for (const auto& s : g) {
      if (s.key[0] == "ppn") continue;
      const std::string name = seriesLabel(s.key[0], "-", s.key[1]);
      if (!at.count(name)) at[name] = f.series.size(), f.series.push_back({name, {}, {}, {}});
      auto& se = f.series[at[name]];
      se.x.push_back(std::stod(s.key[2])), se.y.push_back(s.actions.mean), se.err.push_back(bar(s.actions));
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

std::vector<EpisodeRow> openStudy(const cxxopts::ParseResult& args) {
  const std::string path = requireExistingFile(args, "db");
  std::vector<EpisodeRow> eps = StudyDb(path).episodes();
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
  for (const nbexport::Figure& f : studyFigures(eps)) {
    nbexport::writeFigure(f, out, args["gnuplot"].as<std::string>());
    std::printf("%s/%s.png, .svg, .csv, .gp\n", out.c_str(), f.id.c_str());
  }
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
  const std::vector<std::string> main_group = {"method", "budget", "data"}, case_group = {"method", "budget", "data", "case"};
  std::vector<std::string> sections;
  sections.push_back("Study `" + args["db"].as<std::string>() + "`: " + std::to_string(eps.size()) +
                     " episodes. Made by `" + commandLine("export notebook", argc, argv) + "`.");
  sections.push_back("## Summary\n\nActions per case, time per case, planning time, completion and grasp success "
                     "(means over trials with 95% intervals; the paper's rows where the study holds its cases).\n\n" +
                     formatTable(summarize(eps, main_group), main_group, "md"));
  sections.push_back("## Per case (Fig. 6 and 7)\n\n" + formatTable(summarize(eps, case_group), case_group, "md", false));
  std::vector<nbexport::NotebookFigure> figs;
  for (const nbexport::Figure& f : studyFigures(eps)) {
    nbexport::writeFigure(f, data.string(), args["gnuplot"].as<std::string>());
    figs.push_back({f, (data / (f.id + ".png")).string(), data_rel + "/" + f.id + ".csv"});
  }
  writeText(nb.string(), nbexport::notebookJson("moretree study report", sections, figs));
  std::printf("export notebook: %s (%zu figures; data in %s)\n", nb.string().c_str(), figs.size(), data.string().c_str());
  return 0;
}

}  // namespace

int runExport(int argc, char** argv) {
  return dispatchVerbs("export",
                       {{"notebook", "a study as a Jupyter notebook: tables, figures, code", exportNotebook},
                        {"figures", "a study's figures: PNG, SVG, CSV and gnuplot scripts", exportFigures}},
                       argc, argv);
}

}  // namespace experiments
