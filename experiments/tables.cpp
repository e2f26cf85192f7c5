#include "experiments/tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "experiments/cli.h"

namespace experiments {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Two-sided 95% Student t quantiles for 1..30 degrees of freedom.
const double kT95[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                       2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                       2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};

std::string fieldValue(const EpisodeRow& e, const std::string& f) {
  if (f == "method") return e.key.method;
  if (f == "budget") return e.key.method == "ppn" ? "-" : std::to_string(e.key.budget);
  if (f == "data") return e.key.data_size.empty() ? "-" : e.key.data_size;
  if (f == "threads") return std::to_string(e.key.threads);
  if (f == "case") return e.key.case_name;
  if (f == "set") {
    const size_t slash = e.key.case_name.rfind('/');
    return slash == std::string::npos ? "-" : e.key.case_name.substr(0, slash);
  }
  throw std::invalid_argument("--group: unknown field '" + f + "'");
}

/// "hard" or "simple" when `names` are exactly the published hard or simple cases.
std::string publishedSet(const std::set<std::string>& names) {
  auto expect = [](const char* folder, const char* stem, int n) {
    std::set<std::string> s;
    for (int i = 1; i <= n; ++i) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s/%s%02d.txt", folder, stem, i);
      s.insert(buf);
    }
    return s;
  };
  if (names == expect("hard", "test", 22)) return "hard";
  if (names == expect("simple", "testo", 10)) return "simple";
  return "";
}

std::string label(const std::string& method, int budget) {
  std::string m = method == "mcts" ? "MCTS" : method == "more" ? "MORE" : "PPN";
  return method == "ppn" ? m : m + "-" + std::to_string(budget);
}

}  // namespace

Interval interval95(const std::vector<double>& xs) {
  Interval r;
  double sum = 0;
  for (double x : xs)
    if (!std::isnan(x)) sum += x, ++r.n;
  if (r.n == 0) {
    r.mean = r.half = kNaN;
    return r;
  }
  r.mean = sum / r.n;
  if (r.n < 2) return r;
  double ss = 0;
  for (double x : xs)
    if (!std::isnan(x)) ss += (x - r.mean) * (x - r.mean);
  const double sd = std::sqrt(ss / (r.n - 1));
  const double t = r.n - 1 <= 30 ? kT95[r.n - 2] : 1.960;
  r.half = t * sd / std::sqrt(static_cast<double>(r.n));
  return r;
}

std::string defaultGroupText() {
  std::string t;
  for (const std::string& f : defaultGroup()) t += (t.empty() ? "" : ",") + f;
  return t;
}

std::vector<std::string> parseGroup(const std::string& text) {
  std::vector<std::string> out = splitList(text);
  if (out.empty()) throw std::invalid_argument("--group: no field named");
  for (const std::string& f : out)
    if (f != "set" && f != "method" && f != "budget" && f != "data" && f != "threads" && f != "case")
      throw std::invalid_argument("--group: unknown field '" + f + "' (set, method, budget, data, threads, case)");
  return out;
}

namespace {

/// The episodes of each group, ordered by the fields' values (numbers as numbers): the shown
/// values and the members.
std::vector<std::pair<std::vector<std::string>, std::vector<const EpisodeRow*>>> groupEpisodes(
    const std::vector<EpisodeRow>& eps, const std::vector<std::string>& group) {
  using Key = std::vector<std::pair<std::string, std::string>>;  // (sort key, shown value)
  std::map<Key, std::vector<const EpisodeRow*>> groups;
  for (const EpisodeRow& e : eps) {
    Key k;
    for (const std::string& f : group) {
      const std::string v = fieldValue(e, f);
      char pad[32];
      const int n = f == "budget" ? (e.key.method == "ppn" ? -1 : e.key.budget) : f == "threads" ? e.key.threads : 0;
      std::snprintf(pad, sizeof pad, "%012d", n + 1);
      std::string key = (f == "budget" || f == "threads") ? std::string(pad) : v;
      if (f == "data") {
        // Data sizes such as "10%" and "100%" in numeric order, before any that are not numbers.
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        const bool number = end != v.c_str() && (*end == '\0' || (*end == '%' && end[1] == '\0'));
        char num[48];
        std::snprintf(num, sizeof num, "0%024.6f", x);
        key = number && x >= 0 ? std::string(num) : "1" + v;
      }
      k.push_back({key, v});
    }
    groups[k].push_back(&e);
  }
  std::vector<std::pair<std::vector<std::string>, std::vector<const EpisodeRow*>>> out;
  for (auto& [k, members] : groups) {
    std::vector<std::string> shown;
    for (const auto& kv : k) shown.push_back(kv.second);
    out.emplace_back(std::move(shown), std::move(members));
  }
  return out;
}

}  // namespace

std::vector<GroupSummary> summarize(const std::vector<EpisodeRow>& eps, const std::vector<std::string>& group) {
  std::vector<GroupSummary> out;
  for (const auto& [key, members] : groupEpisodes(eps, group)) {
    GroupSummary g;
    g.key = key;
    g.episodes = static_cast<int>(members.size());
    std::set<std::string> cases, methods;
    std::set<int> budgets;
    std::map<int, std::vector<const EpisodeRow*>> by_trial;
    for (const EpisodeRow* e : members) {
      cases.insert(e->key.case_name);
      methods.insert(e->key.method);
      budgets.insert(e->key.budget);
      by_trial[e->key.trial].push_back(e);
    }
    g.cases = static_cast<int>(cases.size());
    g.trials = static_cast<int>(by_trial.size());
    if (methods.size() == 1 && budgets.size() == 1) {
      g.method = *methods.begin();
      g.budget = *budgets.begin();
      g.case_set = publishedSet(cases);
    }
    std::vector<double> actions, time, completion, grasp, planning;
    for (const auto& [trial, es] : by_trial) {
      double a = 0, s = 0, gr = 0, t = 0, p = 0;
      for (const EpisodeRow* e : es) {
        a += e->actions;
        s += e->success ? 1 : 0;
        gr += e->grasps;
        t += e->planning_s + e->execution_s;
        p += e->planning_s;
      }
      const double n = static_cast<double>(es.size());
      actions.push_back(s > 0 ? a / s : kNaN);
      time.push_back(t / n);
      planning.push_back(p / n);
      completion.push_back(s / n);
      grasp.push_back(gr > 0 ? s / gr : kNaN);
    }
    g.actions = interval95(actions);
    g.time_s = interval95(time);
    g.planning_s = interval95(planning);
    g.completion = interval95(completion);
    g.grasp_success = interval95(grasp);
    out.push_back(std::move(g));
  }
  return out;
}

std::optional<PaperRow> paperReference(const std::string& set, const std::string& method, int budget) {
  if (set == "hard") {
    if (method == "more" && budget == 50) return PaperRow{2.61, 82, 1.0, 0.992, "Table I"};
    if (method == "mcts" && budget == 50) return PaperRow{2.69, 208, 1.0, 0.991, "Table I"};
    if (method == "ppn") return PaperRow{3.68, 8, 1.0, 0.977, "Table I"};
    if (method == "more" && budget == 10) return PaperRow{2.8, 36, std::nullopt, std::nullopt, "Fig. 8"};
    if (method == "mcts" && budget == 10) return PaperRow{3.19, 127, std::nullopt, std::nullopt, "Fig. 8"};
  } else if (set == "simple") {
    if (method == "more" && budget == 50) return PaperRow{2.10, 16, std::nullopt, std::nullopt, "Table II"};
    if (method == "mcts" && budget == 50) return PaperRow{2.20, 32, std::nullopt, std::nullopt, "Table II"};
    if (method == "ppn") return PaperRow{2.70, 4, std::nullopt, std::nullopt, "Table II"};
  }
  return std::nullopt;
}

std::string formatTable(const std::vector<GroupSummary>& groups, const std::vector<std::string>& group,
                        const std::string& format, bool references) {
  if (format != "md" && format != "latex" && format != "csv")
    throw std::invalid_argument("--format: expected md, latex or csv, got '" + format + "'");
  auto num = [](double v, int digits) {
    if (std::isnan(v)) return std::string("-");
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return std::string(b);
  };
  const bool latex = format == "latex";
  const std::string pm = latex ? " $\\pm$ " : " ± ";
  const std::string pct = latex ? "\\%" : "%";
  auto cell = [&](const Interval& i, int digits, double scale, const std::string& unit) {
    if (std::isnan(i.mean)) return std::string("-");
    std::string s = num(i.mean * scale, digits);
    if (i.n > 1) s += pm + num(i.half * scale, digits);
    return s + unit;
  };
  std::ostringstream o;
  if (format == "csv") {
    for (const std::string& f : group) o << f << ",";
    o << "source,episodes,cases,trials,actions,actions_ci95,time_s,time_s_ci95,planning_s,planning_s_ci95,"
         "completion,completion_ci95,grasp_success,grasp_success_ci95\n";
    auto csvNum = [&](double v) { return std::isnan(v) ? std::string("") : num(v, 6); };
    for (const GroupSummary& g : groups) {
      for (const std::string& v : g.key) o << v << ",";
      o << "moretree," << g.episodes << "," << g.cases << "," << g.trials;
      for (const Interval* i : {&g.actions, &g.time_s, &g.planning_s, &g.completion, &g.grasp_success})
        o << "," << csvNum(i->mean) << "," << (i->n > 1 ? csvNum(i->half) : "");
      o << "\n";
      if (!references) continue;
      if (auto p = paperReference(g.case_set, g.method, g.budget)) {
        for (const std::string& v : g.key) o << v << ",";
        o << "paper " << p->source << ",,,," << csvNum(p->actions) << ",," << csvNum(p->time_s) << ",,,,"
          << (p->completion ? csvNum(*p->completion) : "") << ",,"
          << (p->grasp_success ? csvNum(*p->grasp_success) : "") << ",\n";
      }
    }
    return o.str();
  }
  std::vector<std::string> head = group;
  for (const char* h : {"episodes", "actions", "time (s)", "planning (s)", "completion", "grasp success"}) head.push_back(h);
  std::vector<std::vector<std::string>> rows;
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const GroupSummary& g = groups[gi];
    std::vector<std::string> r = g.key;
    r.push_back(std::to_string(g.episodes));
    r.push_back(cell(g.actions, 2, 1, ""));
    r.push_back(cell(g.time_s, 3, 1, ""));
    r.push_back(cell(g.planning_s, 3, 1, ""));
    r.push_back(cell(g.completion, 1, 100, pct));
    r.push_back(cell(g.grasp_success, 1, 100, pct));
    rows.push_back(r);
    if (!references) continue;
    // One paper row after the last of the neighbouring groups it stands for (e.g. the data
    // sizes of one method and budget).
    if (gi + 1 < groups.size() && groups[gi + 1].case_set == g.case_set && groups[gi + 1].method == g.method &&
        groups[gi + 1].budget == g.budget)
      continue;
    if (auto p = paperReference(g.case_set, g.method, g.budget)) {
      std::vector<std::string> ref(group.size(), "");
      ref[0] = "paper, " + label(g.method, g.budget) + " (" + p->source + ")";
      ref.push_back("");
      ref.push_back(num(p->actions, 2));
      ref.push_back(num(p->time_s, 0));
      ref.push_back("");
      ref.push_back(p->completion ? num(*p->completion * 100, 1) + pct : "-");
      ref.push_back(p->grasp_success ? num(*p->grasp_success * 100, 1) + pct : "-");
      rows.push_back(ref);
    }
  }
  if (latex) {
    o << "\\begin{tabular}{" << std::string(group.size(), 'l') << "rrrrrr}\n\\hline\n";
    for (size_t i = 0; i < head.size(); ++i) o << (i ? " & " : "") << head[i];
    o << " \\\\\n\\hline\n";
    for (const auto& r : rows) {
      for (size_t i = 0; i < r.size(); ++i) o << (i ? " & " : "") << r[i];
      o << " \\\\\n";
    }
    o << "\\hline\n\\end{tabular}\n";
    return o.str();
  }
  for (size_t i = 0; i < head.size(); ++i) o << "| " << head[i] << " ";
  o << "|\n";
  for (size_t i = 0; i < head.size(); ++i) o << (i < group.size() ? "| --- " : "| ---: ");
  o << "|\n";
  for (const auto& r : rows) {
    for (const std::string& c : r) o << "| " << c << " ";
    o << "|\n";
  }
  return o.str();
}

std::vector<FailureSummary> summarizeFailures(const std::vector<EpisodeRow>& eps,
                                              const std::vector<std::string>& group) {
  std::vector<FailureSummary> out;
  for (const auto& [key, members] : groupEpisodes(eps, group)) {
    FailureSummary f;
    f.key = key;
    f.episodes = static_cast<int>(members.size());
    for (const EpisodeRow* e : members) {
      // Every failed grasp, in the episodes that went on after it too.
      for (const StepRow& s : e->steps) {
        if (s.action != "grasp" || s.outcome == "success") continue;
        if (s.outcome == "collision") ++f.collision;
        else if (s.outcome == "empty") ++f.empty;
        else if (s.outcome == "wrong-object") ++f.wrong_object;
        else ++f.cause_unrecorded;
        if (!std::isnan(s.max_r)) f.failed_max_r.push_back(s.max_r);
      }
      if (e->success) continue;
      ++f.not_retrieved;
      if (e->end == "grasp-failed") {
        ++f.grasp_failed;
      } else if (e->end == "target-lost") {
        ++f.target_lost;
      } else if (e->end == "action-cap") {
        ++f.action_cap;
      } else {
        ++f.other;
      }
    }
    out.push_back(std::move(f));
  }
  return out;
}

std::string formatFailures(const std::vector<FailureSummary>& rows, const std::vector<std::string>& group,
                           const std::string& format) {
  if (format != "md" && format != "csv")
    throw std::invalid_argument("--format: the failures table is md or csv, got '" + format + "'");
  auto maxR = [](const std::vector<double>& v, bool csv) {
    if (v.empty()) return csv ? std::string(",") : std::string("-");
    double lo = v[0], hi = v[0], sum = 0;
    for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x), sum += x;
    char b[96];
    if (csv)
      std::snprintf(b, sizeof b, "%.4f,%.4f", sum / v.size(), lo);
    else
      std::snprintf(b, sizeof b, "%.2f (%.2f-%.2f)", sum / v.size(), lo, hi);
    return std::string(b);
  };
  std::ostringstream o;
  const bool csv = format == "csv";
  std::vector<std::string> head = group;
  for (const char* h : {"episodes", "not retrieved", "failed grasps: collision", "empty", "wrong object",
                        "cause not recorded", "max R of the failed grasps, mean (range)",
                        "ended: at a failed grasp", "target lost", "action cap", "stuck or fault"})
    head.push_back(h);
  if (csv) {
    for (const std::string& f : group) o << f << ",";
    o << "episodes,not_retrieved,grasp_collision,grasp_empty,grasp_wrong_object,grasp_cause_unrecorded,"
         "failed_grasp_max_r_mean,failed_grasp_max_r_min,end_grasp_failed,target_lost,action_cap,other\n";
  } else {
    for (const std::string& h : head) o << "| " << h << " ";
    o << "|\n";
    for (size_t i = 0; i < head.size(); ++i) o << (i < group.size() ? "| --- " : "| ---: ");
    o << "|\n";
  }
  const char* sep = csv ? "," : " | ";
  for (const FailureSummary& f : rows) {
    o << (csv ? "" : "| ");
    for (const std::string& v : f.key) o << v << sep;
    o << f.episodes << sep << f.not_retrieved << sep << f.collision << sep << f.empty << sep << f.wrong_object << sep
      << f.cause_unrecorded << sep << maxR(f.failed_max_r, csv) << sep << f.grasp_failed << sep << f.target_lost << sep << f.action_cap << sep
      << f.other << (csv ? "\n" : " |\n");
  }
  return o.str();
}

}  // namespace experiments
