#include "experiments/study.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "experiments/tables.h"
#include "tests/test_paths.h"

namespace experiments {
namespace {

namespace fs = std::filesystem;

std::string tempDb(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("moretree_study_" + name + ".db");
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(p.string() + ext);
  return p.string();
}

EpisodeRow episode(const std::string& c, const std::string& m, int budget, int trial, int actions, bool success,
                   int grasps, double plan_s, double exec_s) {
  EpisodeRow e;
  e.key = {c, m, budget, "", 1, trial};
  e.actions = actions;
  e.pushes = actions - grasps;
  e.grasps = grasps;
  e.success = success;
  e.end = success ? "retrieved" : "grasp-failed";
  e.planning_s = plan_s;
  e.execution_s = exec_s;
  StepRow st;
  st.step = 1;
  st.action = "push";
  st.planning_s = plan_s;
  st.iterations = 10;
  st.evaluations = 12;
  st.mean_batch = 1.5;
  e.steps = {st};
  if (grasps > 0) {
    st.step = actions;
    st.action = "grasp";
    st.max_r = success ? 0.95 : 0.85;
    st.outcome = success ? "success" : "wrong-object";
    e.steps.push_back(st);
  }
  return e;
}

TEST(Study, EpisodesAreWrittenOnceAndReadBack) {
  const std::string path = tempDb("roundtrip");
  {
    StudyDb db(path);
    RunInfo r;
    r.config_json = "{}";
    r.command = "test";
    const int64_t run = db.beginRun(r);
    EpisodeRow e = episode("hard/test01.txt", "more", 50, 0, 3, true, 1, 0.5, 1.0);
    e.run_id = run;
    EXPECT_TRUE(db.addEpisode(e));
    EXPECT_FALSE(db.addEpisode(e));  // the same key again: nothing written
    db.endRun(run);
  }
  StudyDb db(path);
  const auto eps = db.episodes(true);
  ASSERT_EQ(eps.size(), 1u);
  EXPECT_EQ(eps[0].key, (EpisodeKey{"hard/test01.txt", "more", 50, "", 1, 0}));
  EXPECT_EQ(eps[0].actions, 3);
  ASSERT_EQ(eps[0].steps.size(), 2u);
  EXPECT_EQ(eps[0].steps[0].evaluations, 12);
  EXPECT_DOUBLE_EQ(eps[0].steps[0].mean_batch, 1.5);
  EXPECT_TRUE(std::isnan(eps[0].steps[0].max_r));  // not given: NULL, read back as NaN
  EXPECT_EQ(eps[0].steps[0].outcome, "");
  EXPECT_EQ(eps[0].steps[1].action, "grasp");
  EXPECT_DOUBLE_EQ(eps[0].steps[1].max_r, 0.95);
  EXPECT_EQ(eps[0].steps[1].outcome, "success");
  EXPECT_EQ(db.countRuns(), 1);

  // Merging a shard adds only what is new, with its run.
  const std::string shard = tempDb("shard");
  {
    StudyDb s(shard);
    const int64_t run = s.beginRun(RunInfo{});
    for (int t = 0; t < 2; ++t) {
      EpisodeRow e = episode("hard/test01.txt", "more", 50, t, 4, true, 1, 0.5, 1.0);
      e.run_id = run;
      s.addEpisode(e);
    }
  }
  EXPECT_EQ(db.merge(shard), 1);  // trial 0 was here already
  EXPECT_EQ(db.episodes().size(), 2u);
  EXPECT_EQ(db.countRuns(), 2);
}

TEST(Study, AnotherSchemaOrNotAStudyIsAClearErrorAndTheFileIsLeftAlone) {
  const std::string path = tempDb("version");
  {
    StudyDb db(path);
  }
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &h), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(h, "UPDATE meta SET value='99' WHERE key='schema_version'", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(h);
  }
  auto bytes = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string before = bytes(path);
  try {
    StudyDb db(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": study schema version 99, this build reads version 2 (and 1, which it migrates)"),
              std::string::npos) << e.what();
  }
  EXPECT_EQ(bytes(path), before);

  const std::string other = tempDb("other");
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(other.c_str(), &h), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(h, "CREATE TABLE t (x INTEGER)", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(h);
  }
  EXPECT_THROW(StudyDb{other}, std::runtime_error);
  const std::string text = tempDb("text");
  std::ofstream(text) << "not a database at all, just some text that is long enough to be a header\n";
  try {
    StudyDb db(text);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

// A study of version 1 (no steps.max_r or steps.outcome) is read as it is, those fields unknown,
// and its first write migrates it; the rows it had stay.
TEST(Study, AVersionOneStudyIsReadAsItIsAndMigratedByItsFirstWrite) {
  const std::string path = tempDb("v1");
  {
    StudyDb db(path);
    EpisodeRow e = episode("hard/test01.txt", "more", 50, 0, 2, false, 1, 0.5, 1.0);
    e.run_id = db.beginRun(RunInfo{});
    ASSERT_TRUE(db.addEpisode(e));
  }
  auto sql = [&](const char* q) {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &h), SQLITE_OK);
    char* err = nullptr;
    EXPECT_EQ(sqlite3_exec(h, q, nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
    sqlite3_free(err);
    sqlite3_close(h);
  };
  auto version = [&] {
    sqlite3* h = nullptr;
    EXPECT_EQ(sqlite3_open(path.c_str(), &h), SQLITE_OK);
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(h, "SELECT value FROM meta WHERE key='schema_version'", -1, &s, nullptr);
    std::string v = sqlite3_step(s) == SQLITE_ROW ? reinterpret_cast<const char*>(sqlite3_column_text(s, 0)) : "";
    sqlite3_finalize(s);
    sqlite3_close(h);
    return v;
  };
  // What a version-1 build wrote.
  sql("ALTER TABLE steps DROP COLUMN outcome; ALTER TABLE steps DROP COLUMN max_r; "
      "UPDATE meta SET value='1' WHERE key='schema_version'");
  ASSERT_EQ(version(), "1");
  {
    StudyDb db(path);
    const auto eps = db.episodes(true);
    ASSERT_EQ(eps.size(), 1u);
    ASSERT_EQ(eps[0].steps.size(), 2u);
    EXPECT_EQ(eps[0].steps[1].action, "grasp");
    EXPECT_TRUE(std::isnan(eps[0].steps[1].max_r));
    EXPECT_EQ(eps[0].steps[1].outcome, "");
    const auto f = summarizeFailures(eps, defaultGroup());
    ASSERT_EQ(f.size(), 1u);
    EXPECT_EQ(f[0].cause_unrecorded, 1);
    EXPECT_EQ(f[0].wrong_object, 0);
  }
  EXPECT_EQ(version(), "1");  // reading changed nothing
  {
    StudyDb db(path);
    const int64_t run = db.beginRun(RunInfo{});
    EpisodeRow e = episode("hard/test01.txt", "more", 50, 1, 2, false, 1, 0.5, 1.0);
    e.run_id = run;
    EXPECT_TRUE(db.addEpisode(e));
    e.key.trial = 0;
    EXPECT_FALSE(db.addEpisode(e));  // there already
  }
  EXPECT_EQ(version(), "2");
  StudyDb db(path);
  const auto eps = db.episodes(true);
  ASSERT_EQ(eps.size(), 2u);
  EXPECT_EQ(eps[0].steps[1].outcome, "");  // trial 0, written by version 1
  EXPECT_TRUE(std::isnan(eps[0].steps[1].max_r));
  EXPECT_EQ(eps[1].steps[1].outcome, "wrong-object");
  EXPECT_DOUBLE_EQ(eps[1].steps[1].max_r, 0.85);
}

// What failed: each failed grasp by its recorded outcome, with its max R, in retrieved episodes
// too, and how the others ended, per group.
TEST(Tables, FailuresCountEachCauseAndTheMaxROfTheFailedGrasps) {
  std::vector<EpisodeRow> eps;
  eps.push_back(episode("hard/test01.txt", "more", 50, 0, 3, true, 1, 0.5, 1.0));
  eps.push_back(episode("hard/test02.txt", "more", 50, 0, 2, false, 1, 0.5, 1.0));  // wrong object, 0.85
  EpisodeRow c = episode("hard/test03.txt", "more", 50, 0, 2, false, 1, 0.5, 1.0);
  c.steps.back().outcome = "collision";
  c.steps.back().max_r = 0.81;
  eps.push_back(c);
  EpisodeRow lost = episode("hard/test04.txt", "more", 50, 0, 2, false, 0, 0.5, 1.0);
  lost.end = "target-lost";
  eps.push_back(lost);
  EpisodeRow cap = episode("hard/test05.txt", "more", 50, 0, 16, false, 0, 0.5, 1.0);
  cap.end = "action-cap";
  eps.push_back(cap);
  // Retrieved at its second grasp, after one that closed on nothing.
  EpisodeRow retried = episode("hard/test06.txt", "more", 50, 0, 3, true, 2, 0.5, 1.0);
  StepRow miss = retried.steps.back();
  miss.step = 2, miss.outcome = "empty", miss.max_r = 0.90;
  retried.steps.insert(retried.steps.end() - 1, miss);
  eps.push_back(retried);
  eps.push_back(episode("hard/test01.txt", "mcts", 50, 0, 3, true, 1, 0.5, 1.0));
  const auto f = summarizeFailures(eps, defaultGroup());
  ASSERT_EQ(f.size(), 2u);  // mcts-50 first, then more-50
  EXPECT_EQ(f[0].not_retrieved, 0);
  const FailureSummary& m = f[1];
  EXPECT_EQ(m.episodes, 6);
  EXPECT_EQ(m.not_retrieved, 4);
  EXPECT_EQ(m.wrong_object, 1);
  EXPECT_EQ(m.collision, 1);
  EXPECT_EQ(m.empty, 1);  // of the retrieved episode
  EXPECT_EQ(m.cause_unrecorded, 0);
  EXPECT_EQ(m.grasp_failed, 2);
  EXPECT_EQ(m.target_lost, 1);
  EXPECT_EQ(m.action_cap, 1);
  EXPECT_EQ(m.other, 0);
  ASSERT_EQ(m.failed_max_r.size(), 3u);
  const std::string md = formatFailures(f, defaultGroup(), "md");
  EXPECT_NE(md.find("| hard | more | 50 | - | 6 | 4 | 1 | 1 | 1 | 0 | 0.85 (0.81-0.90) | 2 | 1 | 1 | 0 |"),
            std::string::npos) << md;
  const std::string csv = formatFailures(f, defaultGroup(), "csv");
  EXPECT_NE(csv.find("hard,more,50,-,6,4,1,1,1,0,0.8533,0.8100,2,1,1,0\n"), std::string::npos) << csv;
  EXPECT_THROW(formatFailures(f, defaultGroup(), "latex"), std::invalid_argument);
}

// The metrics of method.md per trial, then mean and 95% interval over trials, by hand.
TEST(Tables, MetricsMatchHandComputedValues) {
  std::vector<EpisodeRow> eps = {
      // trial 0: 3 + 5 actions, 1 retrieval -> 8 actions per case; grasps 1 + 2, 1 held -> 1/3
      episode("simple/a.txt", "more", 10, 0, 3, true, 1, 1.0, 2.0),
      episode("simple/b.txt", "more", 10, 0, 5, false, 2, 3.0, 2.0),
      // trial 1: 2 + 4 actions, 2 retrievals -> 3; grasps 1 + 1 -> 1
      episode("simple/a.txt", "more", 10, 1, 2, true, 1, 1.0, 1.0),
      episode("simple/b.txt", "more", 10, 1, 4, true, 1, 1.0, 1.0),
  };
  const auto g = summarize(eps, {"method", "budget"});
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].episodes, 4);
  EXPECT_EQ(g[0].cases, 2);
  EXPECT_EQ(g[0].trials, 2);
  EXPECT_DOUBLE_EQ(g[0].actions.mean, 5.5);                 // (8 + 3) / 2
  EXPECT_NEAR(g[0].actions.half, 12.706 * 2.5, 1e-9);  // t(1) * sd / sqrt(2), sd = 5 / sqrt(2)
  EXPECT_DOUBLE_EQ(g[0].completion.mean, 0.75);             // (1/2 + 1) / 2
  EXPECT_NEAR(g[0].grasp_success.mean, (1.0 / 3 + 1.0) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(g[0].time_s.mean, (4.0 + 2.0) / 2);      // (3 + 5) / 2 and (2 + 2) / 2
  EXPECT_DOUBLE_EQ(g[0].planning_s.mean, 1.5);
  // A trial without a retrieval has no actions-per-case; the interval uses the others.
  const Interval one = interval95(std::vector<double>{2.0, std::nan("")});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 2.0);
  EXPECT_DOUBLE_EQ(one.half, 0.0);
}

// The case set is the case's folder: Table I's hard cases and Table II's simple ones are two
// rows of one method and budget, never one mixed row.
TEST(Tables, TheSetFieldKeepsTheCaseFoldersApart) {
  const std::vector<EpisodeRow> eps = {
      episode("hard/test01.txt", "mcts", 50, 0, 3, true, 1, 1.0, 1.0),
      episode("hard/test02.txt", "mcts", 50, 0, 5, true, 1, 1.0, 1.0),
      episode("simple/testo01.txt", "mcts", 50, 0, 1, true, 1, 1.0, 1.0),
      episode("loose.txt", "mcts", 50, 0, 2, false, 1, 1.0, 1.0),
  };
  const auto g = summarize(eps, {"set", "method", "budget"});
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0].key, (std::vector<std::string>{"-", "mcts", "50"}));
  EXPECT_EQ(g[1].key, (std::vector<std::string>{"hard", "mcts", "50"}));
  EXPECT_DOUBLE_EQ(g[1].actions.mean, 4.0);
  EXPECT_EQ(g[2].key, (std::vector<std::string>{"simple", "mcts", "50"}));
  EXPECT_DOUBLE_EQ(g[2].actions.mean, 1.0);
  EXPECT_EQ(summarize(eps, {"method", "budget"}).size(), 1u);
  EXPECT_EQ(parseGroup("set,method"), (std::vector<std::string>{"set", "method"}));
  EXPECT_THROW(parseGroup("sets"), std::invalid_argument);
}

TEST(Tables, OutputMatchesTheGoldenTables) {
  std::vector<EpisodeRow> eps;
  for (int t = 0; t < 2; ++t)
    for (int c = 1; c <= 22; ++c) {
      char name[32];
      std::snprintf(name, sizeof name, "hard/test%02d.txt", c);
      eps.push_back(episode(name, "more", 50, t, 2 + (c + t) % 2, true, 1, 0.25, 0.75));
    }
  eps.push_back(episode("cases/case000.txt", "mcts", 10, 0, 4, false, 2, 1.0, 1.0));
  const std::vector<std::string> group = {"method", "budget"};
  const auto g = summarize(eps, group);
  EXPECT_EQ(formatTable(g, group, "md"),
            "| method | budget | episodes | actions | time (s) | planning (s) | completion | grasp success |\n"
            "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n"
            "| mcts | 10 | 1 | - | 2.000 | 1.000 | 0.0% | 0.0% |\n"
            "| more | 50 | 44 | 2.50 ± 0.00 | 1.000 ± 0.000 | 0.250 ± 0.000 | 100.0 ± 0.0% | 100.0 ± 0.0% |\n"
            "| paper, MORE-50 (Table I) |  |  | 2.61 | 82 |  | 100.0% | 99.2% |\n");
  EXPECT_EQ(formatTable(g, group, "csv", false),
            "method,budget,source,episodes,cases,trials,actions,actions_ci95,time_s,time_s_ci95,planning_s,"
            "planning_s_ci95,completion,completion_ci95,grasp_success,grasp_success_ci95\n"
            "mcts,10,moretree,1,1,1,,,2.000000,,1.000000,,0.000000,,0.000000,\n"
            "more,50,moretree,44,22,2,2.500000,0.000000,1.000000,0.000000,0.250000,0.000000,1.000000,0.000000,"
            "1.000000,0.000000\n");
  const std::string tex = formatTable(g, group, "latex");
  EXPECT_NE(tex.find("\\begin{tabular}{llrrrrrr}"), std::string::npos);
  EXPECT_NE(tex.find("2.50 $\\pm$ 0.00"), std::string::npos);
  EXPECT_NE(tex.find("100.0 $\\pm$ 0.0\\%"), std::string::npos);
  EXPECT_THROW(formatTable(g, group, "html"), std::invalid_argument);
  EXPECT_THROW(parseGroup("method,colour"), std::invalid_argument);
}

// Fig. 8's data sizes: in numeric order (10%, 25%, 100%, then labels that are not numbers), and
// one paper row after the sizes of one method and budget, not one after each.
TEST(Tables, DataSizesSortAsNumbersAndShareOnePaperRow) {
  std::vector<EpisodeRow> eps;
  for (const char* size : {"100%", "shipped", "25%", "10%"})
    for (int c = 1; c <= 22; ++c) {
      char name[32];
      std::snprintf(name, sizeof name, "hard/test%02d.txt", c);
      EpisodeRow e = episode(name, "more", 50, 0, 3, true, 1, 0.25, 0.75);
      e.key.data_size = size;
      eps.push_back(e);
    }
  const std::vector<std::string> group = {"method", "budget", "data"};
  const auto g = summarize(eps, group);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[0].key[2], "10%");
  EXPECT_EQ(g[1].key[2], "25%");
  EXPECT_EQ(g[2].key[2], "100%");
  EXPECT_EQ(g[3].key[2], "shipped");
  const std::string md = formatTable(g, group, "md");
  const size_t first = md.find("| paper, MORE-50 (Table I) |");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(md.find("| paper, MORE-50", first + 1), std::string::npos);
  EXPECT_GT(first, md.find("| more | 50 | shipped |"));  // after the group's last row
}

#ifdef MORE_BINARY
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int waitFor(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// A real `moretree eval` process killed midway (SIGINT, SIGTERM, SIGKILL) loses at most the
// episode in flight; the same command again runs only the rest, never duplicates one, and
// ends with the episodes of a run straight through.
TEST(Study, AKilledEvalResumesWithoutDuplicates) {
  auto command = [](const std::string& db) {
    return std::vector<std::string>{MORE_BINARY, "eval", "--cases", testing_paths::sourceDir() + "/data/cases",
                                    "--limit", "3", "--methods", "mcts,ppn", "--budgets", "5", "--trials", "2",
                                    "--db", db};
  };
  const std::string straight = tempDb("straight");
  ASSERT_EQ(waitFor(spawn(command(straight))), 0);
  std::map<EpisodeKey, EpisodeRow> want;
  for (const EpisodeRow& e : StudyDb(straight).episodes()) want[e.key] = e;
  ASSERT_EQ(want.size(), 12u);

  for (int sig : {SIGINT, SIGTERM, SIGKILL}) {
    SCOPED_TRACE(sig);
    const std::string path = tempDb("killed" + std::to_string(sig));
    const pid_t pid = spawn(command(path));
    size_t before = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (!fs::exists(path)) continue;
      try {
        before = StudyDb(path).finished().size();
      } catch (const std::exception&) {
        continue;  // the writer is creating it
      }
      if (before >= 2) break;
    }
    ASSERT_GE(before, 2u);
    kill(pid, sig);
    const int status = waitFor(pid);
    EXPECT_TRUE(WIFSIGNALED(status)) << status;
    std::map<EpisodeKey, EpisodeRow> first;
    for (const EpisodeRow& e : StudyDb(path).episodes()) first[e.key] = e;
    EXPECT_GE(first.size(), before);  // nothing written was lost
    EXPECT_LT(first.size(), 12u);     // it was stopped midway

    ASSERT_EQ(waitFor(spawn(command(path))), 0);
    const std::vector<EpisodeRow> all = StudyDb(path).episodes();
    EXPECT_EQ(all.size(), 12u);  // no duplicates (and nothing missing)
    for (const EpisodeRow& e : all) {
      ASSERT_TRUE(want.count(e.key));
      const EpisodeRow& w = want[e.key];
      EXPECT_EQ(e.actions, w.actions);  // the same episode as straight through (fixed seeds)
      EXPECT_EQ(e.success, w.success);
      EXPECT_EQ(e.end, w.end);
      if (first.count(e.key)) {
        EXPECT_EQ(e.planning_s, first[e.key].planning_s);  // kept, not run again
      }
    }
  }
}

// Whole episodes on two workers (two logical devices, both the CPU) give the episodes of one.
TEST(Study, TwoWorkersGiveTheEpisodesOfOne) {
  auto command = [](const std::string& db, const std::vector<std::string>& extra) {
    std::vector<std::string> c = {MORE_BINARY, "eval", "--cases", testing_paths::sourceDir() + "/data/cases",
                                  "--limit", "3", "--methods", "more,ppn", "--budgets", "5", "--trials", "2",
                                  "--db", db};
    c.insert(c.end(), extra.begin(), extra.end());
    return c;
  };
  const std::string one = tempDb("workers1"), two = tempDb("workers2");
  ASSERT_EQ(waitFor(spawn(command(one, {}))), 0);
  ASSERT_EQ(waitFor(spawn(command(two, {"--workers", "2", "--devices", "cpu,cpu"}))), 0);
  std::map<EpisodeKey, EpisodeRow> a;
  for (const EpisodeRow& e : StudyDb(one).episodes()) a[e.key] = e;
  const std::vector<EpisodeRow> b = StudyDb(two).episodes();
  ASSERT_EQ(a.size(), 12u);
  ASSERT_EQ(b.size(), 12u);
  for (const EpisodeRow& e : b) {
    ASSERT_TRUE(a.count(e.key)) << e.key.case_name;
    EXPECT_EQ(e.actions, a[e.key].actions);
    EXPECT_EQ(e.success, a[e.key].success);
  }
}

std::string runCapture(const std::string& cmd, int& rc) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  rc = pclose(p);
  return out;
}

TEST(Sweep, BadSpecsAreClearErrorsAndWriteNothing) {
  const std::string data = testing_paths::sourceDir() + "/tests/experiments/data/";
  const std::string db = tempDb("sweep_bad");
  int rc = 0;
  std::string out = runCapture(std::string(MORE_BINARY) + " sweep --spec " + data + "sweep_bad_axis.json --db " + db, rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("sweep_bad_axis.json: unknown axis or setting 'colour'"), std::string::npos) << out;
  out = runCapture(std::string(MORE_BINARY) + " sweep --spec " + data + "sweep_missing_ppn.json --db " + db, rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("sweep_missing_ppn.json: ppn: checkpoint"), std::string::npos) << out;
  EXPECT_NE(out.find("no_such_ppn.pt: no such file"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(db));
}

#ifdef MORE_MPIEXEC
// `mpirun -np 2 moretree sweep` (each rank its share, merged by rank 0) gives the same episode
// set as one process.
TEST(Sweep, TwoMpiRanksGiveTheEpisodesOfOne) {
  const std::string spec = testing_paths::sourceDir() + "/tests/experiments/data/sweep_small.json";
  const std::string one = tempDb("sweep_one"), two = tempDb("sweep_two");
  int rc = 0;
  std::string out = runCapture(std::string(MORE_BINARY) + " sweep --spec " + spec + " --db " + one, rc);
  ASSERT_EQ(rc, 0) << out;
  out = runCapture(std::string(MORE_MPIEXEC) + " -np 2 --oversubscribe --allow-run-as-root " + MORE_BINARY +
                       " sweep --spec " + spec + " --db " + two, rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("merged 8 episodes from 2 shards"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(two + ".rank1"));
  std::map<EpisodeKey, EpisodeRow> a;
  for (const EpisodeRow& e : StudyDb(one).episodes()) a[e.key] = e;
  const std::vector<EpisodeRow> b = StudyDb(two).episodes();
  ASSERT_EQ(a.size(), 8u);  // mcts-5 and ppn, 2 cases x 2 trials
  ASSERT_EQ(b.size(), 8u);
  for (const EpisodeRow& e : b) {
    ASSERT_TRUE(a.count(e.key)) << e.key.case_name;
    EXPECT_EQ(e.actions, a[e.key].actions);
    EXPECT_EQ(e.success, a[e.key].success);
    EXPECT_EQ(e.end, a[e.key].end);
  }
  // Run again: everything is there, nothing runs twice.
  out = runCapture(std::string(MORE_MPIEXEC) + " -np 2 --oversubscribe --allow-run-as-root " + MORE_BINARY +
                       " sweep --spec " + spec + " --db " + two, rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(StudyDb(two).episodes().size(), 8u);
}
#endif
#endif

}  // namespace
}  // namespace experiments
