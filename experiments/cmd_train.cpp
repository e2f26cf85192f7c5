// `moretree train gpn` and `moretree eval gpn`: a GPN trained from the project's own simulated
// grasp attempts, and its checks against the physics.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <type_traits>

#include "engine/planner.h"
#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/drawing.h"
#include "experiments/png_io.h"
#include "experiments/solver.h"
#include "nets/grasp_data.h"
#include "nets/torch_evaluator.h"
#include "nets/torch_info.h"
#include "nets/train.h"
#include "sim/case_generator.h"
#include "sim/grasp_check.h"
#include "sim/random_push.h"
#include "sim/renderer.h"

namespace experiments {
namespace {

using nlohmann::json;

// The shard files of comma-separated folders, each folder's in name order.
std::vector<std::string> shardFiles(const std::string& list, const std::string& stem) {
  std::vector<std::string> files;
  for (const std::string& dir : splitList(list)) {
    if (!std::filesystem::is_directory(dir)) throw std::invalid_argument("--data: " + dir + " is not a folder");
    std::vector<std::string> here;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".shard" && e.path().filename().string().rfind(stem, 0) == 0) here.push_back(e.path().string());
    if (here.empty()) throw std::invalid_argument("--data: no " + stem + "*.shard files in " + dir);
    std::sort(here.begin(), here.end());
    files.insert(files.end(), here.begin(), here.end());
  }
  if (files.empty()) throw std::invalid_argument("--data: no folder given");
  return files;
}

int trainGpn(int argc, char** argv) {
  cxxopts::Options opts("moretree train gpn",
                        "Train a GPN on grasp shards (collect grasps); held-out scenes give the "
                        "precision and recall of 'value > R_g*' against the physics outcome");
  opts.add_options()("data", "folders of grasps_*.shard, comma-separated", cxxopts::value<std::string>())
      ("out", "checkpoint to write", cxxopts::value<std::string>())
      ("init", "start from this GPN checkpoint (its width and normalisation) instead of random weights",
       cxxopts::value<std::string>())
      ("width", "network width (1.0: the paper's)", cxxopts::value<double>()->default_value("0.25"))
      ("epochs", "passes over the attempts", cxxopts::value<int>()->default_value("10"))
      ("batch", "(state, angle) images per step", cxxopts::value<int>()->default_value("32"))
      ("collision-weight", "loss: mean over the grasps run with physics + this x mean over the "
                           "colliding descents", cxxopts::value<double>()->default_value("0.5"))
      ("rare-positives", "each success of a state with k successes weighs max(1, this / k) in the "
                         "mean over the grasps run with physics (0: off)",
       cxxopts::value<double>()->default_value("0"))
      ("minutes", "stop training after this long (0: the epochs decide)", cxxopts::value<double>()->default_value("0"))
      ("lr", "Adam learning rate", cxxopts::value<double>()->default_value("1e-3"))
      ("device", "cpu | cuda", cxxopts::value<std::string>()->default_value("cpu"))
      ("holdout", "scenes with index % N == 0 are held out", cxxopts::value<int>()->default_value("10"))
      ("window", "crop each image to this window of its rotated frame around its labels, as the "
                 "evaluator does (0: the whole frame; default: nets.window)", cxxopts::value<int>());
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("data") || !args.count("out")) throw std::invalid_argument("--data and --out are required");
  const Config cfg = resolveConfig(args);
  const double rare = args["rare-positives"].as<double>();
  if (!(rare >= 0) || !std::isfinite(rare))
    throw std::invalid_argument("--rare-positives: expected a finite number >= 0, got " + std::to_string(rare));
  const std::vector<std::string> files = shardFiles(args["data"].as<std::string>(), "grasps_");
  std::vector<nets::GraspSample> samples;
  for (const std::string& f : files) {
    auto s = nets::readGraspShard(f);
    samples.insert(samples.end(), std::make_move_iterator(s.begin()), std::make_move_iterator(s.end()));
  }
  nets::TrainConfig tc;
  tc.device = args["device"].as<std::string>();
  if (tc.device == "cpu") nets::setCpuThreads(cfg.nets.cpu_threads);
  tc.epochs = args["epochs"].as<int>();
  tc.batch = args["batch"].as<int>();
  tc.lr = args["lr"].as<double>();
  tc.seed = cfg.seed;
  tc.holdout_every = args["holdout"].as<int>();
  tc.collision_weight = args["collision-weight"].as<double>();
  tc.rare_positives = rare;
  tc.window = args.count("window") ? args["window"].as<int>() : cfg.nets.window;
  tc.max_seconds = 60.0 * args["minutes"].as<double>();
  tc.log_every = 500;
  tc.threshold = cfg.search.grasp_threshold;
  tc.keep_normalisation = args.count("init") > 0;
  nets::Network net = args.count("init") ? nets::Network::load(args["init"].as<std::string>())
                                         : nets::Network(nets::gpnSpec(args["width"].as<double>()), cfg.seed);
  if (net.spec().kind != "gpn") throw std::invalid_argument("--init: " + args["init"].as<std::string>() + " is not a GPN");
  net.setCommand(commandLine("train", argc, argv));
  std::printf("train gpn: %zu observations from %zu shards\n", samples.size(), files.size());
  const nets::TrainReport r = nets::trainGpn(net, samples, tc, [](const std::string& l) {
    std::printf("  %s\n", l.c_str());
    std::fflush(stdout);
  });
  std::printf("train gpn: %lld training images cropped to a %d px window, %lld whole\n", r.windowed_items,
              tc.window, r.whole_items);
  if (tc.rare_positives > 0)
    std::printf("train gpn: %lld successes weigh more than 1 (--rare-positives %g), %.0f in all\n",
                r.weighted_successes, tc.rare_positives, r.success_weight);
  net.save(args["out"].as<std::string>());
  std::printf("train gpn: %lld training / %lld held-out attempts, %d steps, loss %.4f -> %.4f, "
              "%.1f s; held out, value > %.2f against the outcome: precision %.3f, recall %.3f (tp %lld "
              "fp %lld fn %lld tn %lld); of those run with physics: precision %.3f, recall %.3f (tp "
              "%lld fp %lld fn %lld tn %lld); %s\n",
              r.train_attempts, r.test_attempts, r.steps, r.first_loss, r.last_loss, r.seconds,
              tc.threshold, r.precision(), r.recall(), r.tp, r.fp, r.fn, r.tn, r.simPrecision(),
              r.simRecall(), r.sim_tp, r.sim_fp, r.sim_fn, r.sim_tn, args["out"].as<std::string>().c_str());
  return 0;
}

template <class T>
std::vector<T> perStage(const std::string& flag, const std::string& text, size_t stages) {
  std::vector<T> out;
  for (const std::string& v : splitList(text)) {
    try {
      size_t used = 0;
      const double x = std::stod(v, &used);
      if (used != v.size() || (std::is_integral_v<T> && x != std::floor(x))) throw std::invalid_argument(v);
      out.push_back(static_cast<T>(x));
    } catch (const std::exception&) {
      throw std::invalid_argument("--" + flag + ": '" + v + "' is not a " + (std::is_integral_v<T> ? "whole " : "") + "number");
    }
  }
  if (out.size() == 1) out.resize(stages, out.front());
  if (out.size() != stages)
    throw std::invalid_argument("--" + flag + ": expected 1 or " + std::to_string(stages) + " values, got " + text);
  return out;
}

// Scene indices of the k-th --data folder are moved up by k times this, so that two
// collections' scene 3 stay two scenes (in the held-out split, the counts and the fractions).
// A multiple of 10^6 keeps every scene's index modulo any --holdout that divides it.
constexpr int kFolderSceneStride = 1000000;

// Every push record of the comma-separated folders' shards, in order; `shards`, where given,
// gets the number of shard files read.
std::vector<nets::PushRecord> readPushRecords(const std::string& folders, size_t* shards = nullptr) {
  std::vector<nets::PushRecord> records;
  if (shards) *shards = 0;
  int k = 0;
  for (const std::string& dir : splitList(folders)) {
    for (const std::string& f : shardFiles(dir, "scene_")) {
      auto r = nets::readPushShard(f);
      for (nets::PushRecord& rec : r) {
        if (rec.scene < 0 || rec.scene >= kFolderSceneStride)
          throw std::invalid_argument(f + ": scene index " + std::to_string(rec.scene) + " outside [0, " +
                                      std::to_string(kFolderSceneStride) + ")");
        rec.scene += k * kFolderSceneStride;
      }
      records.insert(records.end(), std::make_move_iterator(r.begin()), std::make_move_iterator(r.end()));
      if (shards) ++*shards;
    }
    ++k;
  }
  return records;
}

int trainPpn(int argc, char** argv) {
  cxxopts::Options opts("moretree train ppn",
                        "Train a PPN on the search's push shards (collect mcts) with the paper's "
                        "two-stage recipe; held-out scenes give the loss, |value - Q| and how often the "
                        "best predicted push is the tree's best");
  opts.add_options()("data", "folders of scene_*.shard, comma-separated", cxxopts::value<std::string>())
      ("out", "checkpoint to write (after each stage)", cxxopts::value<std::string>())
      ("init", "start from this PPN checkpoint (its width and normalisation): resumes a run",
       cxxopts::value<std::string>())
      ("width", "network width (1.0: the paper's)", cxxopts::value<double>()->default_value("0.25"))
      ("epochs", "epochs per stage, comma-separated (one value per stage)", cxxopts::value<std::string>()->default_value("50,20"))
      ("batch", "pushes per step, per stage", cxxopts::value<std::string>()->default_value("8,28"))
      ("lr", "Adam learning rate, per stage", cxxopts::value<std::string>()->default_value("1e-4,1e-5"))
      ("lr-final", "the first stage anneals to this (cosine); later stages keep theirs",
       cxxopts::value<double>()->default_value("1e-8"))
      ("stages", "which stages to run, e.g. 2 to fine-tune an --init checkpoint", cxxopts::value<std::string>()->default_value("1,2"))
      ("fraction", "train on this share of the training scenes (data-size ablation)", cxxopts::value<double>()->default_value("1"))
      ("minutes", "time cap of the whole run, shared by the stages as their epochs (0: none)",
       cxxopts::value<double>()->default_value("0"))
      ("curve", "CSV of the loss curve (stage, epoch, train and held-out figures)", cxxopts::value<std::string>()->default_value(""))
      ("resume", "go on from --out where an earlier run stopped (its .train.json and .adam beside it)",
       cxxopts::value<bool>()->default_value("false"))
      ("stop-after", "end cleanly before an epoch that would end after this many minutes, leaving the "
                     "schedule to a --resume (0: no limit)", cxxopts::value<double>()->default_value("0"))
      ("device", "cpu | cuda", cxxopts::value<std::string>()->default_value("cpu"))
      ("adam", "on CUDA: fused (one multi-tensor kernel a step) | loop (torch::optim::Adam's own step)",
       cxxopts::value<std::string>()->default_value("fused"))
      ("holdout", "scenes with index % N == 0 are held out (0: none)", cxxopts::value<int>()->default_value("10"))
      ("min-visits", "leave out searched pushes visited fewer times than this (1: all, the paper's)",
       cxxopts::value<int>()->default_value("1"))
      ("max-depth", "train only on the trees' states at most this deep (0: the roots; -1: all, the paper's); "
                    "the held-out figures keep every depth", cxxopts::value<int>()->default_value("-1"))
      ("weight-decay", "Adam's L2 penalty on the weights (0: none, the paper's)", cxxopts::value<double>()->default_value("0"))
      ("rank-weight", "add a listwise ranking term over each state's searched pushes with this weight (batches "
                      "are then whole states; 0: off, the paper's loss)", cxxopts::value<double>()->default_value("0"))
      ("rank-temp", "the ranking term's temperature: softmax(Q / T) against softmax(value / T)",
       cxxopts::value<double>()->default_value("0.1"))
      ("best", "also keep the network of the epoch with the lowest held-out loss here (over the stages and "
               "across --resume): the held-out loss is lowest within a few epochs and then rises as the "
               "network learns the training scenes", cxxopts::value<std::string>()->default_value(""));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("data") || !args.count("out")) throw std::invalid_argument("--data and --out are required");
  const std::string best_path = args["best"].as<std::string>();
  if (!best_path.empty() && args["holdout"].as<int>() < 1)
    throw std::invalid_argument("--best picks an epoch by its held-out loss: it needs --holdout N (N >= 1)");
  if (!best_path.empty() && best_path == args["out"].as<std::string>())
    throw std::invalid_argument("--best: " + best_path + " is --out itself; name another file");
  if (args["min-visits"].as<int>() < 1) throw std::invalid_argument("--min-visits: expected at least 1");
  if (args["max-depth"].as<int>() < -1) throw std::invalid_argument("--max-depth: expected -1 (all) or at least 0");
  if (!(args["weight-decay"].as<double>() >= 0)) throw std::invalid_argument("--weight-decay: expected at least 0");
  if (!(args["rank-weight"].as<double>() >= 0)) throw std::invalid_argument("--rank-weight: expected at least 0");
  if (!(args["rank-temp"].as<double>() > 0)) throw std::invalid_argument("--rank-temp: expected above 0");
  const std::string adam = args["adam"].as<std::string>();
  if (adam != "fused" && adam != "loop") throw std::invalid_argument("--adam: expected fused or loop, got '" + adam + "'");
  const Config cfg = resolveConfig(args);
  size_t shards = 0;
  const std::vector<nets::PushRecord> records = readPushRecords(args["data"].as<std::string>(), &shards);
  const std::vector<int> epochs = perStage<int>("epochs", args["epochs"].as<std::string>(), 2);
  const std::vector<int> batch = perStage<int>("batch", args["batch"].as<std::string>(), 2);
  const std::vector<double> lr = perStage<double>("lr", args["lr"].as<std::string>(), 2);
  std::vector<int> stages;
  for (int s : perStage<int>("stages", args["stages"].as<std::string>(), splitList(args["stages"].as<std::string>()).size())) {
    if (s != 1 && s != 2) throw std::invalid_argument("--stages: expected 1 and/or 2, got " + std::to_string(s));
    stages.push_back(s);
  }
  const std::string out = args["out"].as<std::string>(), curve = args["curve"].as<std::string>();
  // The flags that shape the batches and the steps, kept in .train.json for a --resume to check.
  json schedule = {{"stages", stages},
                         {"epochs", epochs},
                         {"batch", batch},
                         {"lr", lr},
                         {"lr-final", args["lr-final"].as<double>()},
                         {"fraction", args["fraction"].as<double>()},
                         {"holdout", args["holdout"].as<int>()},
                         {"min-visits", args["min-visits"].as<int>()},
                         {"minutes", args["minutes"].as<double>()},
                         {"seed", cfg.seed}};
  // Flags added later enter the schedule only when set, so that a run begun by an older build
  // still resumes; one set at the start must be set alike at the resume.
  if (args["max-depth"].as<int>() != -1) schedule["max-depth"] = args["max-depth"].as<int>();
  if (args["weight-decay"].as<double>() != 0) schedule["weight-decay"] = args["weight-decay"].as<double>();
  if (args["rank-weight"].as<double>() != 0) {
    schedule["rank-weight"] = args["rank-weight"].as<double>();
    schedule["rank-temp"] = args["rank-temp"].as<double>();
  }
  const std::string state_path = out + ".train.json";
  // --resume: the checkpoint, Adam's state and the progress that the last run wrote after its
  // last finished epoch.
  size_t first_stage = 0;
  int first_epoch = 0;
  double seconds = 0;  // training seconds so far, the curve's clock (a resume goes on from it)
  const std::string header = "stage,epoch,train_loss,val_loss,val_mae,val_top1,lr,seconds,top1_chance,regret,regret_chance,root_top1,root_chance\n";
  std::string csv = header;
  // --best: the lowest held-out loss so far and where it was (kept in .train.json for a resume).
  json best = {{"val_loss", nullptr}, {"stage", 0}, {"epoch", 0}};
  const bool resume = args["resume"].as<bool>();
  if (resume) {
    if (args.count("init")) throw std::invalid_argument("--resume continues " + out + ": leave out --init");
    if (!std::filesystem::exists(state_path)) throw std::invalid_argument("--resume: " + state_path + " does not exist");
    json st;
    try {
      std::ifstream in(state_path);
      st = json::parse(in);
      // A run begun by an older build (other curve columns, perhaps fewer schedule flags) is
      // refused first.
      csv = st.value("curve", csv);
      if (csv.compare(0, header.size(), header) != 0)
        throw std::invalid_argument("its curve has other columns than this build writes (" + header.substr(0, header.size() - 1) +
                                    "): a run begun by an older moretree");
      // The schedule must match, or the resumed run would not be the run it continues: the flag
      // that differs is named with the value it was started with.
      const json& started = st.at("schedule");
      for (const auto& [flag, value] : schedule.items())
        if (!started.contains(flag) || started.at(flag) != value)
          throw std::invalid_argument("it was started with " +
                                      (started.contains(flag) ? "--" + flag + " " + started.at(flag).dump()
                                                              : "no --" + flag) +
                                      ", not " + value.dump());
      for (const auto& [flag, value] : started.items())
        if (!schedule.contains(flag))
          throw std::invalid_argument("it was started with --" + flag + " " + value.dump() + ", not without it");
      first_stage = st.at("stage_index").get<size_t>();
      first_epoch = st.at("epochs_done").get<int>();
      seconds = st.value("seconds", 0.0);
      if (st.contains("best")) best = st.at("best");
    } catch (const std::exception& e) {
      throw std::invalid_argument("--resume: " + state_path + ": " + e.what());
    }
  }
  nets::Network net = resume ? nets::Network::load(out)
                      : args.count("init") ? nets::Network::load(args["init"].as<std::string>())
                                           : nets::Network(nets::ppnSpec(args["width"].as<double>()), cfg.seed);
  if (net.spec().kind != "ppn") throw std::invalid_argument("--init: " + args["init"].as<std::string>() + " is not a PPN");
  if (!resume) net.setCommand(commandLine("train", argc, argv));
  auto saveState = [&](size_t stage_index, int epochs_done, double seconds_done) {
    const json st = {{"stage_index", stage_index}, {"epochs_done", epochs_done}, {"seconds", seconds_done},
                     {"finished", stage_index >= stages.size()}, {"schedule", schedule}, {"curve", csv},
                     {"best", best}};
    writeText(state_path, st.dump(2) + "\n");
  };
  if (first_stage >= stages.size()) {
    std::printf("train ppn: %s has finished its schedule; nothing to resume\n", out.c_str());
    return 0;
  }
  std::printf("train ppn: %zu push records from %zu shards%s\n", records.size(), shards,
              resume ? (", resuming stage " + std::to_string(stages[first_stage]) + " after " +
                        std::to_string(first_epoch) + " epochs").c_str()
                     : "");
  double epochs_all = 0;
  for (int s : stages) epochs_all += epochs[s - 1];
  if (args["device"].as<std::string>() == "cpu") nets::setCpuThreads(cfg.nets.cpu_threads);
  const auto t0 = std::chrono::steady_clock::now();
  const double stop_after = 60.0 * args["stop-after"].as<double>();
  for (size_t k = first_stage; k < stages.size(); ++k) {
    const int s = stages[k];
    nets::PpnTrainConfig tc;
    tc.device = args["device"].as<std::string>();
    tc.epochs = epochs[s - 1];
    tc.batch = batch[s - 1];
    tc.lr = lr[s - 1];
    tc.lr_final = s == 1 ? args["lr-final"].as<double>() : tc.lr;
    tc.eta = cfg.search.eta;
    tc.seed = cfg.seed + static_cast<uint64_t>(s);
    tc.holdout_every = args["holdout"].as<int>();
    tc.fraction = args["fraction"].as<double>();
    tc.min_visits = args["min-visits"].as<int>();
    tc.max_depth = args["max-depth"].as<int>();
    tc.weight_decay = args["weight-decay"].as<double>();
    tc.rank_weight = args["rank-weight"].as<double>();
    tc.rank_temp = args["rank-temp"].as<double>();
    tc.subset_seed = cfg.seed;
    tc.max_seconds = 60.0 * args["minutes"].as<double>() * tc.epochs / epochs_all;
    tc.log_every = 500;
    tc.fused_adam = adam == "fused";
    // A later stage, or a resumed run, keeps the normalisation it started with.
    tc.keep_normalisation = k > 0 || args.count("init") > 0 || resume;
    tc.first_epoch = k == first_stage ? first_epoch : 0;
    tc.checkpoint = out;
    if (stop_after > 0) {
      tc.stop_seconds = stop_after - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (tc.stop_seconds <= 0) break;
    }
    const nets::PpnTrainReport r = nets::trainPpn(
        net, records, tc,
        [&](const nets::PpnEpoch& e) {
          char line[256];
          std::snprintf(line, sizeof line, "%d,%d,%.6g,%.6g,%.6g,%.4f,%.3g,%.1f,%.4f,%.4f,%.4f,%.4f,%.4f\n", s, e.epoch,
                        e.train_loss, e.val_loss, e.val_mae, e.val_top1, e.lr, seconds + e.seconds, e.top1_chance,
                        e.regret, e.regret_chance, e.root_top1, e.root_chance);
          csv += line;
          if (!curve.empty()) writeText(curve, csv);
          // An epoch cut short by a cap is not a candidate: a resume runs it again.
          if (!best_path.empty() && e.complete && std::isfinite(e.val_loss) &&
              (best["val_loss"].is_null() || e.val_loss < best["val_loss"].get<double>())) {
            net.save(best_path);
            best = {{"val_loss", e.val_loss}, {"stage", s}, {"epoch", e.epoch}};
          }
          if (e.complete) saveState(e.epoch < tc.epochs ? k : k + 1, e.epoch < tc.epochs ? e.epoch : 0, seconds + e.seconds);
        },
        [s](const std::string& l) {
          std::printf("  stage %d %s\n", s, l.c_str());
          std::fflush(stdout);
        });
    seconds += r.seconds;
    net.save(out);
    const nets::PpnEpoch last = r.epochs.empty() ? nets::PpnEpoch{} : r.epochs.back();
    std::printf("train ppn: stage %d (batch %d, lr %g): %lld training labels of %lld states in %d scenes, %lld "
                "held-out labels of %lld states in %d scenes; %d steps, %d of %d epochs done, loss %.4f -> %.4f, "
                "%.1f s; held out: loss %.4f, |value - Q| %.4f, best push agrees in %.1f%% (chance %.1f%%), regret %.4f "
                "(chance %.4f), at its %d tree roots in %.1f%% (chance %.1f%%); %s\n",
                s, tc.batch, tc.lr, r.train_labels, r.train_states, r.train_scenes, r.test_labels, r.test_states,
                r.test_scenes, r.steps, r.epochs_done, tc.epochs, r.first_loss, r.last_loss, r.seconds, last.val_loss,
                last.val_mae, 100.0 * last.val_top1, 100.0 * last.top1_chance, last.regret, last.regret_chance,
                last.root_states, 100.0 * last.root_top1, 100.0 * last.root_chance, out.c_str());
    if (r.epochs_done < tc.epochs) {
      std::printf("train ppn: stopped in stage %d; `--resume` with the same flags goes on\n", s);
      break;
    }
  }
  if (!best_path.empty() && !best["val_loss"].is_null())
    std::printf("train ppn: the lowest held-out loss so far, %.4f, was after stage %d's epoch %d: %s (judge it on "
                "scenes other than the held-out ones that picked it, e.g. with `eval ppn`)\n",
                best["val_loss"].get<double>(), best["stage"].get<int>(), best["epoch"].get<int>(), best_path.c_str());
  return 0;
}

int evalGpn(int argc, char** argv) {
  cxxopts::Options opts("moretree eval gpn",
                        "Check a GPN against the physics: on fresh generated scenes (and after "
                        "random pushes), the best grasp of every state that has a feasible grasp "
                        "is executed; on a folder of cases, no false 'graspable' before a push");
  opts.add_options()("model", "GPN checkpoint", cxxopts::value<std::string>())
      ("scenes", "fresh scenes (from --seed)", cxxopts::value<int>()->default_value("20"))
      ("pushes", "random pushes per scene", cxxopts::value<int>()->default_value("3"))
      ("adversarial", "scenes as the benchmark's: packed so that the target cannot be grasped before a push "
       "(the case generator's check; default: packed, unchecked)")
      ("pick", "each push the best of K random valid pushes by the model's max R where it leads: "
               "the states a search on its value reaches (1: random)", cxxopts::value<int>()->default_value("1"))
      ("leaning", "every state one in which a push tipped an object onto a neighbour (more than 10 degrees "
                  "from its nearest face), found with up to K random valid pushes, that object the target "
                  "(as `collect grasps --leaning`; 0: off)", cxxopts::value<int>()->default_value("0"))
      ("regrasp", "every state after the first is the scene a failed grasp left (the state an episode "
                  "retries in): the first of up to K random collision-free grasps on the target, tried from the "
                  "state before, that fails, moves something and leaves the target inside (the same states for "
                  "every model); a random valid push where none does (0: off)",
       cxxopts::value<int>()->default_value("0"))
      ("cases", "folder of cases whose initial states must not look graspable", cxxopts::value<std::string>()->default_value(""))
      ("device", "cpu | cuda", cxxopts::value<std::string>()->default_value("cpu"))
      ("gating", "the published finger-window gating of the map (default: nets.gating)", cxxopts::value<bool>())
      ("gate-cap", "also run every collision-free grasp of each feasible state with physics and count the "
       "states where the gate admits a successful one: the most the best grasp can hold under this gate (slow)")
      ("pictures", "folder for a picture of every feasible state whose best grasp failed: the map on the "
       "target, the best grasp (white) drawn over a grasp that holds (green)", cxxopts::value<std::string>()->default_value(""))
      ("pair-angles", "score each grasp with orientations k and k + 8 (one grasp, the fingers swapped) "
       "together: off (the published maximum), min or mean of the two", cxxopts::value<std::string>()->default_value("off"))
      ("out", "JSON report", cxxopts::value<std::string>()->default_value("runs/eval_gpn.json"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("model")) throw std::invalid_argument("--model is required");
  const std::string pictures = args["pictures"].as<std::string>();
  if (!pictures.empty()) std::filesystem::create_directories(pictures);
  const Config cfg = resolveConfig(args);
  nets::TorchEvalConfig tc = torchEvalConfig(cfg);
  tc.device = args["device"].as<std::string>();
  if (args.count("gating")) tc.gating = args["gating"].as<bool>();
  nets::TorchEvaluator net(std::make_shared<nets::Network>(nets::Network::load(args["model"].as<std::string>())), nullptr, tc);
  // --pair-angles: orientations k and k + 8 are one grasp of the parallel gripper (the fingers
  // swapped), seen by the network in two frames turned 180 degrees apart. min / mean score each
  // with the lesser / the mean of its two values, and the best grasp is picked from that map
  // (also by --pick); off: the published maximum over all 16.
  const std::string pair = args["pair-angles"].as<std::string>();
  if (pair != "off" && pair != "min" && pair != "mean")
    throw std::invalid_argument("--pair-angles: expected off, min or mean, got '" + pair + "'");
  struct Paired {
    nets::TorchEvaluator& net;
    std::string pair;
    std::vector<nets::GraspResult> evaluateGrasps(std::vector<nets::GraspQuery> qs) {
      if (pair == "off") return net.evaluateGrasps(qs);
      for (auto& q : qs) q.want_map = true;
      std::vector<nets::GraspResult> rs = net.evaluateGrasps(qs);
      const int k = nets::kGraspAngles;
      for (auto& r : rs) {
        const size_t plane = r.map.size() / k;
        const int n = static_cast<int>(std::lround(std::sqrt(static_cast<double>(plane))));
        std::vector<float> m(r.map.size());
        for (int a = 0; a < k; ++a)
          for (size_t i = 0; i < plane; ++i) {
            const float x = r.map[a * plane + i], y = r.map[((a + k / 2) % k) * plane + i];
            m[a * plane + i] = pair == "min" ? std::min(x, y) : 0.5f * (x + y);
          }
        const size_t best = static_cast<size_t>(std::max_element(m.begin(), m.end()) - m.begin());
        nets::GraspResult paired;  // no grasp (angle -1) where the paired map is zero everywhere
        if (m[best] > 0) {
          paired.value = m[best];
          paired.angle = static_cast<int>(best / plane);
          paired.row = static_cast<int>((best % plane) / n);
          paired.col = static_cast<int>(best % n);
        }
        paired.map = std::move(m);
        r = std::move(paired);
      }
      return rs;
    }
  } ev{net, pair};
  const double thr = cfg.search.grasp_threshold;
  sim::World world(cfg.sim);
  sim::Renderer renderer(cfg.sim.workspace);
  sim::GraspSearch exhaustive = cfg.cases.grasp_search;
  exhaustive.max_candidates = 100000;
  const bool gate_cap = args.count("gate-cap") > 0;
  const int pick = args["pick"].as<int>();
  if (pick < 1 || pick > 100) throw std::invalid_argument("--pick: expected 1..100");
  const int leaning_tries = args["leaning"].as<int>();
  if (leaning_tries < 0 || leaning_tries > 100000) throw std::invalid_argument("--leaning: expected 0..100000 pushes");
  if (leaning_tries > 0 && pick > 1) throw std::invalid_argument("--leaning: not with --pick (each finds its own pushes)");
  long long leaning_pushes = 0;
  const int regrasp_tries = args["regrasp"].as<int>();
  if (regrasp_tries < 0 || regrasp_tries > 1000) throw std::invalid_argument("--regrasp: expected 0..1000 grasps");
  if (regrasp_tries > 0 && (pick > 1 || leaning_tries > 0))
    throw std::invalid_argument("--regrasp: not with --pick or --leaning (each finds its own states)");
  long long regrasp_run = 0;
  // States left by a failed grasp (of all, and the feasible ones), where the best grasp held, and
  // those above R_g*; and where max R > R_g* though no grasp holds.
  int regrasp_states = 0, regrasp_feasible = 0, regrasp_held = 0, regrasp_sure = 0, regrasp_sure_held = 0;
  int regrasp_infeasible_sure = 0;
  // A grasp pose's orientation as the map's index, in [0, kGraspAngles).
  auto angleIndex = [](const sim::Grasp& s) {
    const int k = nets::kGraspAngles;
    return (static_cast<int>(std::lround(s.theta * k / (2 * M_PI))) % k + k) % k;
  };
  int feasible = 0, held = 0, states = 0, admitted = 0;
  int sure = 0, sure_held = 0;  // feasible states with max R > R_g*: where a planner grasps
  // Feasible states whose target leans on something (more than sim::kLeaningDegrees from its
  // nearest face: tipped by a push), and those of them where the best grasp held.
  int leaning = 0, leaning_held = 0, leaning_sure = 0, leaning_sure_held = 0;
  int leaning_states = 0;  // of all states, feasible or not
  // States without any grasp that holds where max R > R_g* all the same (of them leaning).
  int infeasible_sure = 0, leaning_infeasible_sure = 0;
  json per_state = json::array();  // the feasible states: the GPN's best grasp and its outcome
  sim::CaseGeneratorConfig gen = cfg.cases;
  gen.adversarial = args.count("adversarial") > 0;
  for (int i = 0; i < args["scenes"].as<int>(); ++i) {
    world.load(std::make_shared<const sim::Scene>(sim::generateCase(cfg.seed, i, gen, cfg.sim).scene));
    std::mt19937_64 rng(cfg.seed * 31 + i);
    for (int p = 0; p <= args["pushes"].as<int>(); ++p) {
      bool after_failed = false;
      if (p > 0 && regrasp_tries > 0) {
        std::vector<sim::Grasp> cands = sim::freeTargetGrasps(world, renderer.render(world.state()), 2, nets::kGraspAngles);
        std::shuffle(cands.begin(), cands.end(), rng);
        after_failed = sim::failedGraspState(world, cands, regrasp_tries, &regrasp_run) >= 0;
        if (!after_failed) {
          const auto push = sim::randomValidPush(world, rng);
          if (!push) break;
          world.push(*push);
        }
      } else if (leaning_tries > 0) {
        const int j = sim::pushUntilLeaning(world, rng, leaning_tries, sim::kLeaningDegrees, &leaning_pushes);
        if (j < 0) break;
        if (j != 0) world.restore(sim::withTarget(world.state(), j));
      } else if (p > 0 && pick > 1) {
        const bool moved = sim::pushBestOfRandom(world, rng, pick, [&](const sim::World& w) -> std::optional<double> {
          const auto o = std::make_shared<const sim::Observation>(renderer.render(w.state()));
          return ev.evaluateGrasps({{o, false}}).front().value;
        });
        if (!moved) break;
      } else if (p > 0) {
        const auto push = sim::randomValidPush(world, rng);
        if (!push) break;
        world.push(*push);
      }
      const sim::State st = world.state();
      const auto obs = std::make_shared<const sim::Observation>(renderer.render(st));
      ++states;
      const double lean = sim::leanDegrees(st.pose(0));
      leaning_states += lean > sim::kLeaningDegrees;
      regrasp_states += after_failed;
      // With --gate-cap every successful grasp of the state, else the first one found.
      const std::vector<sim::Grasp> good = sim::searchTargetGrasps(world, *obs, exhaustive, !gate_cap).successes;
      if (good.empty()) {
        // No grasp holds here: a planner that sees max R > R_g* grasps and fails.
        if (ev.evaluateGrasps({{obs, false}}).front().value > thr) {
          ++infeasible_sure;
          leaning_infeasible_sure += lean > sim::kLeaningDegrees;
          regrasp_infeasible_sure += after_failed;
        }
        world.restore(st);
        continue;
      }
      ++feasible;
      world.restore(st);
      const nets::GraspResult g = ev.evaluateGrasps({{obs, gate_cap || !pictures.empty()}}).front();
      sim::GraspOutcome outcome = sim::GraspOutcome::Empty;
      if (g.angle >= 0) outcome = world.grasp(engine::graspFromResult(g, cfg.sim.workspace)).outcome;
      held += outcome == sim::GraspOutcome::Success;
      if (g.value > thr) ++sure, sure_held += outcome == sim::GraspOutcome::Success;
      if (lean > sim::kLeaningDegrees) {
        ++leaning, leaning_held += outcome == sim::GraspOutcome::Success;
        if (g.value > thr) ++leaning_sure, leaning_sure_held += outcome == sim::GraspOutcome::Success;
      }
      if (after_failed) {
        ++regrasp_feasible, regrasp_held += outcome == sim::GraspOutcome::Success;
        if (g.value > thr) ++regrasp_sure, regrasp_sure_held += outcome == sim::GraspOutcome::Success;
      }
      if (!pictures.empty() && outcome != sim::GraspOutcome::Success) {
        const std::string name = "scene" + std::to_string(i) + "_push" + std::to_string(p) + "_" +
                                 (g.angle >= 0 ? sim::graspOutcomeName(outcome) : "none") + ".png";
        const std::vector<uint8_t> img = graspPicture(*obs, g, cfg.sim, {good.front()});
        writePng8(pictures + "/" + name, obs->size, obs->size, 3, img.data());
      }
      // Beside it, the first grasp found that holds (pixel and orientation of its pose).
      const sim::Pixel gp = sim::worldToPixel(cfg.sim.workspace, good.front().x, good.front().y);
      const int ga = angleIndex(good.front());
      per_state.push_back({{"scene", i}, {"pushes", p}, {"max_r", g.value}, {"row", g.row}, {"col", g.col},
                           {"angle", g.angle}, {"outcome", g.angle >= 0 ? sim::graspOutcomeName(outcome) : "none"},
                           {"holds", {{"row", gp.row}, {"col", gp.col}, {"angle", ga}}},
                           {"target_lean_deg", lean}, {"after_failed_grasp", after_failed}});
      if (outcome != sim::GraspOutcome::Success && g.angle >= 0) {
        // Both grasps again from the restored state: the physics gives each the same outcome.
        const sim::Grasp best = engine::graspFromResult(g, cfg.sim.workspace);
        world.restore(st);
        const bool again = world.grasp(best).outcome == outcome;
        world.restore(st);
        const bool holds = world.grasp(good.front()).outcome == sim::GraspOutcome::Success;
        per_state.back()["same_outcome_again"] = again;
        per_state.back()["holds_again"] = holds;
        // Where the physics flips: the best grasp moved 1 and 2 px (2 and 4 mm at 224 px) either
        // way along its closing axis and across it, and turned by 180 degrees (the same fingers'
        // axis, the fingers swapped). One letter each: s success, c collision, e empty, w wrong.
        const double res = cfg.sim.workspace.resolution;
        auto probe = [&](double along, double across, double turn) {
          sim::Grasp q = best;
          q.x += res * (along * std::cos(best.theta) - across * std::sin(best.theta));
          q.y += res * (along * std::sin(best.theta) + across * std::cos(best.theta));
          q.theta += turn;
          world.restore(st);
          return sim::graspOutcomeName(world.grasp(q).outcome)[0];
        };
        std::string along, across;
        for (int d : {-2, -1, 1, 2}) along += probe(d, 0, 0), across += probe(0, d, 0);
        per_state.back()["along_m2m1p1p2"] = along;
        per_state.back()["across_m2m1p1p2"] = across;
        per_state.back()["turned"] = std::string(1, probe(0, 0, M_PI));
      }
      if (gate_cap) {
        // The map is the network's sigmoid (> 0 everywhere) times the gate, truncated to the
        // target: a successful grasp is admitted where its pixel and orientation are not zero.
        const int n = obs->size;  // the map is [kGraspAngles][n][n]
        int in = 0;
        for (const sim::Grasp& s : good) {
          const sim::Pixel px = sim::worldToPixel(cfg.sim.workspace, s.x, s.y);
          const int a = angleIndex(s);
          in += g.map[(static_cast<size_t>(a) * n + px.row) * n + px.col] > 0.0f;
        }
        admitted += in > 0;
        per_state.back()["successes"] = good.size();
        per_state.back()["admitted"] = in;
      }
      world.restore(st);
    }
  }
  json report = {{"model", args["model"].as<std::string>()}, {"states", states},
                 {"feasible_states", feasible}, {"best_grasp_held", held},
                 {"best_grasp_success", feasible ? double(held) / feasible : 0.0},
                 {"pick", pick}, {"adversarial", gen.adversarial}, {"pair_angles", pair}, {"feasible_above_threshold", sure}, {"above_threshold_held", sure_held},
                 {"leaning_degrees", sim::kLeaningDegrees}, {"states_leaning", leaning_states}, {"feasible_leaning", leaning}, {"leaning_held", leaning_held},
                 {"leaning_above_threshold", leaning_sure}, {"leaning_above_threshold_held", leaning_sure_held},
                 {"infeasible_above_threshold", infeasible_sure},
                 {"leaning_infeasible_above_threshold", leaning_infeasible_sure},
                 {"leaning_tries", leaning_tries}, {"leaning_pushes", leaning_pushes},
                 {"regrasp_tries", regrasp_tries}, {"regrasp_grasps_run", regrasp_run},
                 {"states_after_failed_grasp", regrasp_states}, {"feasible_after_failed_grasp", regrasp_feasible},
                 {"after_failed_grasp_held", regrasp_held}, {"after_failed_grasp_above_threshold", regrasp_sure},
                 {"after_failed_grasp_above_threshold_held", regrasp_sure_held},
                 {"after_failed_grasp_infeasible_above_threshold", regrasp_infeasible_sure},
                 {"feasible", per_state}};
  std::printf("eval gpn: %d states, %d with a feasible grasp; the GPN's best grasp held the "
              "target in %d (%.1f%%)\n", states, feasible, held, feasible ? 100.0 * held / feasible : 0.0);
  std::printf("eval gpn: of the %d feasible states with max R > %.2f (where a planner grasps), the best grasp "
              "held in %d (%.1f%%)%s\n", sure, thr, sure_held, sure ? 100.0 * sure_held / sure : 0.0,
              pick > 1 ? (", pushes picked as the best of " + std::to_string(pick) + " by max R").c_str() : "");
  std::printf("eval gpn: in %d of the %d states the target leans more than %.0f degrees from its nearest face "
              "(tipped onto something), %d of them feasible; the best grasp held in %d, and in %d of the %d of them "
              "with max R > %.2f\n",
              leaning_states, states, sim::kLeaningDegrees, leaning, leaning_held, leaning_sure_held, leaning_sure, thr);
  std::printf("eval gpn: of all %d states with max R > %.2f, the best grasp held in %d (%.1f%%); %d have no grasp "
              "that holds (%d of them with the target leaning)%s\n",
              sure + infeasible_sure, thr, sure_held,
              sure + infeasible_sure ? 100.0 * sure_held / (sure + infeasible_sure) : 0.0, infeasible_sure,
              leaning_infeasible_sure,
              leaning_tries > 0 ? (", each state found with up to " + std::to_string(leaning_tries) +
                                   " random pushes (" + std::to_string(leaning_pushes) + " simulated)").c_str() : "");
  if (regrasp_tries > 0)
    std::printf("eval gpn: %d states left by a failed grasp (%lld grasps run to find them), %d of them feasible; "
                "the best grasp held in %d, and in %d of the %d of them with max R > %.2f; %d more with max R > "
                "%.2f have no grasp that holds\n",
                regrasp_states, regrasp_run, regrasp_feasible, regrasp_held, regrasp_sure_held, regrasp_sure, thr,
                regrasp_infeasible_sure, thr);
  if (gate_cap) {
    report["gate_admits"] = admitted;
    std::printf("eval gpn: the gate admits a successful grasp in %d of the %d (%.1f%%: the most the best grasp "
                "can hold under this gate)\n", admitted, feasible, feasible ? 100.0 * admitted / feasible : 0.0);
  }
  const std::string cases = args["cases"].as<std::string>();
  if (!cases.empty()) {
    int below = 0, total = 0;
    json per = json::array();
    for (const std::string& f : sim::listCaseFiles(cases)) {
      const sim::State st = world.load(std::make_shared<const sim::Scene>(sim::loadScene(f, cfg.sim.workspace)));
      const auto obs = std::make_shared<const sim::Observation>(renderer.render(st));
      const nets::GraspResult g = ev.evaluateGrasps({{obs, true}}).front();
      double sum = 0;
      for (float x : g.map) sum += x;
      below += g.value <= thr;
      ++total;
      per.push_back({{"case", std::filesystem::path(f).filename().string()}, {"max_r", g.value},
                     {"row", g.row}, {"col", g.col}, {"angle", g.angle}, {"map_sum", sum}});
    }
    report["cases"] = per;
    report["cases_below_threshold"] = below;
    std::printf("eval gpn: %d of %d cases in %s have max R <= %.2f before a push\n", below, total,
                cases.c_str(), thr);
  }
  const std::string out = args["out"].as<std::string>();
  writeText(out, report.dump(2) + "\n");
  return 0;
}

}  // namespace

int runTrain(int argc, char** argv) {
  return dispatchVerbs("train", {{"gpn", "train a GPN on grasp shards", trainGpn},
                                 {"ppn", "train a PPN on push shards (collect mcts)", trainPpn}},
                       argc, argv);
}

int evalGpnCommand(int argc, char** argv) { return evalGpn(argc, argv); }

int evalPpnCommand(int argc, char** argv) {
  cxxopts::Options opts("moretree eval ppn",
                        "A PPN's held-out figures on push records (collect mcts), every scene held out and the "
                        "network left as it is: the loss, |value - Q|, and how often its best push is the tree's "
                        "best, at every state and at the tree roots, each beside a random push's");
  opts.add_options()("model", "PPN checkpoint", cxxopts::value<std::string>())
      ("data", "folders of scene_*.shard files (comma-separated)", cxxopts::value<std::string>())
      ("min-visits", "leave out searched pushes visited fewer times than this", cxxopts::value<int>()->default_value("1"))
      ("device", "cpu | cuda", cxxopts::value<std::string>()->default_value("cpu"))
      ("out", "JSON report (empty: none)", cxxopts::value<std::string>()->default_value(""));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("model") || !args.count("data")) throw std::invalid_argument("--model and --data are required");
  if (args["min-visits"].as<int>() < 1) throw std::invalid_argument("--min-visits: expected at least 1");
  const Config cfg = resolveConfig(args);
  const std::string model = args["model"].as<std::string>();
  nets::Network net = nets::Network::load(model);
  if (net.spec().kind != "ppn") throw std::invalid_argument("--model: " + model + " is not a PPN");
  const std::vector<nets::PushRecord> records = readPushRecords(args["data"].as<std::string>());
  nets::PpnTrainConfig tc;
  tc.device = args["device"].as<std::string>();
  tc.eta = cfg.search.eta;
  tc.min_visits = args["min-visits"].as<int>();
  if (tc.device == "cpu") nets::setCpuThreads(cfg.nets.cpu_threads);
  nets::PpnTrainReport rep;
  const nets::PpnEpoch e = nets::evaluatePpn(net, records, tc, &rep);
  std::printf("eval ppn: %lld labels of %lld states in %d scenes; loss %.4f, |value - Q| %.4f, best push agrees in "
              "%.1f%% (chance %.1f%%), regret %.4f (chance %.4f); at %d tree roots %.1f%% (chance %.1f%%); %.1f s\n",
              rep.test_labels, rep.test_states, rep.test_scenes, e.val_loss, e.val_mae, 100.0 * e.val_top1,
              100.0 * e.top1_chance, e.regret, e.regret_chance, e.root_states, 100.0 * e.root_top1, 100.0 * e.root_chance,
              rep.seconds);
  const std::string out = args["out"].as<std::string>();
  if (!out.empty()) {
    const json j = {{"model", model}, {"data", args["data"].as<std::string>()}, {"min_visits", tc.min_visits},
                    {"labels", rep.test_labels}, {"states", rep.test_states}, {"scenes", rep.test_scenes},
                    {"loss", e.val_loss}, {"mae", e.val_mae}, {"top1", e.val_top1}, {"top1_chance", e.top1_chance},
                    {"regret", e.regret}, {"regret_chance", e.regret_chance}, {"root_states", e.root_states},
                    {"root_top1", e.root_top1}, {"root_chance", e.root_chance}, {"seconds", rep.seconds}};
    writeText(out, j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace experiments
