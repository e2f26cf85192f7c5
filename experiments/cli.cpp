#include "experiments/cli.h"
#include "experiments/png_io.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace experiments {

void addCommonOptions(cxxopts::Options& opts) {
  opts.add_options("common")
      ("config", "JSON config file applied over the defaults (configs/paper.json holds them)",
       cxxopts::value<std::string>()->default_value(""))
      ("set", "override one key, section.key=value (repeatable; see `moretree config show`)",
       cxxopts::value<std::vector<std::string>>())
      ("seed", "master seed (overrides the config's seed)", cxxopts::value<uint64_t>())
      ("v,verbose", "more log output")
      ("h,help", "print this help");
}

namespace {

// cxxopts's message for a value it cannot read ("Argument 'abc' failed to parse") does not say
// which flag it was given to: find the flag on the command line and name it.
std::string badValueMessage(int argc, char** argv, const std::string& what) {
  const std::string open = "\u2018", close = "\u2019";  // cxxopts's quotes
  const size_t a = what.find(open), b = what.rfind(close);
  if (a == std::string::npos || b == std::string::npos || b < a + open.size()) return what;
  const std::string value = what.substr(a + open.size(), b - a - open.size());
  std::string flag;
  for (int i = 1; i < argc && flag.empty(); ++i) {
    const std::string arg = argv[i];
    if (arg.size() < 2 || arg[0] != '-') continue;
    const size_t eq = arg.find('=');
    if (eq != std::string::npos ? arg.substr(eq + 1) == value : i + 1 < argc && value == argv[i + 1])
      flag = arg.substr(0, eq);
  }
  return (flag.empty() ? "" : flag + ": ") + "cannot read '" + value + "' as " +
         (flag.empty() ? "a flag's" : "its") + " value (see --help)";
}

}  // namespace

bool parseOrHelp(cxxopts::Options& opts, int argc, char** argv, cxxopts::ParseResult& out) {
  // Every subcommand answers --help, whether or not it took the common options.
  try {
    opts.add_options()("h,help", "print this help");
  } catch (const cxxopts::exceptions::option_already_exists&) {
  }
  try {
    out = opts.parse(argc, argv);
  } catch (const cxxopts::exceptions::incorrect_argument_type& e) {
    throw std::invalid_argument(badValueMessage(argc, argv, e.what()));
  }
  if (!out.unmatched().empty())
    throw std::invalid_argument("unexpected argument '" + out.unmatched().front() +
                                "' (a switch takes its value as --name=false)");
  if (out.count("help")) {
    std::cout << opts.help() << std::endl;
    return false;
  }
  return true;
}

Config resolveConfig(const cxxopts::ParseResult& args) {
  spdlog::set_level(args.count("verbose") ? spdlog::level::debug : spdlog::level::info);
  std::vector<std::string> sets;
  if (args.count("set")) sets = args["set"].as<std::vector<std::string>>();
  Config cfg = loadConfig(args["config"].as<std::string>(), sets);
  if (args.count("seed")) cfg.seed = args["seed"].as<uint64_t>();
  return cfg;
}

Config startRun(const cxxopts::ParseResult& args, std::string& out) {
  Config cfg = resolveConfig(args);
  out = args["out"].as<std::string>();
  makeOutputDir(out);
  writeResolvedConfig(cfg, out);
  return cfg;
}

int dispatchVerbs(const std::string& command, const std::vector<Verb>& verbs, int argc,
                  char** argv) {
  std::string usage = "usage: moretree " + command + " <";
  for (size_t i = 0; i < verbs.size(); ++i) usage += (i ? "|" : "") + std::string(verbs[i].name);
  usage += "> [flags]\n";
  for (const Verb& v : verbs) {
    usage += "  " + std::string(v.name);
    usage.append(static_cast<size_t>(std::max(1, 10 - static_cast<int>(std::string(v.name).size()))), ' ');
    usage += std::string(v.summary) + "\n";
  }
  usage += "`moretree " + command + " VERB --help` lists each verb's flags.\n";
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << usage;
    return argc < 2 ? 2 : 0;
  }
  for (const Verb& v : verbs)
    if (argv[1] == std::string(v.name)) return v.run(argc - 1, argv + 1);
  std::cerr << "moretree " << command << ": unknown verb '" << argv[1] << "'\n" << usage;
  return 2;
}

namespace {
template <typename T, typename Conv>
std::vector<T> parseList(const std::string& text, const std::string& flag, Conv conv) {
  const std::string name = flag.rfind("--", 0) == 0 ? flag : "--" + flag;  // callers give either
  std::vector<T> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      T v = conv(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw std::invalid_argument(name + ": '" + item + "' is not a number");
    }
  }
  if (out.empty()) throw std::invalid_argument(name + ": empty list");
  return out;
}
}  // namespace

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<int> parseIntList(const std::string& text, const std::string& flag) {
  return parseList<int>(text, flag, [](const std::string& s, size_t* u) { return std::stoi(s, u); });
}

std::vector<double> parseDoubleList(const std::string& text, const std::string& flag) {
  return parseList<double>(text, flag,
                           [](const std::string& s, size_t* u) { return std::stod(s, u); });
}

std::pair<int, int> parseRange(const std::string& text, const std::string& flag) {
  const auto dash = text.find('-');
  if (dash == std::string::npos) {
    const int v = parseIntList(text, flag).at(0);
    return {v, v};
  }
  const int lo = parseIntList(text.substr(0, dash), flag).at(0);
  const int hi = parseIntList(text.substr(dash + 1), flag).at(0);
  if (hi < lo) throw std::invalid_argument("--" + flag + ": '" + text + "' is an empty range");
  return {lo, hi};
}

void makeOutputDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create output folder: " + ec.message());
}

void writeText(const std::string& path, const std::string& text) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) makeOutputDir(parent.string());
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << text;
  if (!f) throw std::runtime_error(path + ": write failed");
}

std::string hostName() {
  char b[256] = {0};
  if (gethostname(b, sizeof b - 1) != 0) return "unknown";
  return b;
}

std::string requireExistingFile(const cxxopts::ParseResult& args, const std::string& flag) {
  if (!args.count(flag)) throw std::invalid_argument("--" + flag + " is required");
  const std::string path = args[flag].as<std::string>();
  if (!std::filesystem::exists(path)) throw std::invalid_argument("--" + flag + " " + path + ": no such file");
  return path;
}

std::string commandLine(const std::string& command, int argc, char** argv) {
  std::string s = "moretree " + command;
  for (int i = 0; i < argc; ++i) s += std::string(" ") + argv[i];
  return s;
}

void writeObservation(const sim::Observation& obs, const std::string& dir,
                      const std::string& prefix) {
  const int n = obs.size;
  const std::string base = dir + "/" + prefix;
  writePng8(base + "color.png", n, n, 3, obs.color.data());
  // Height as false colour (0 .. 0.1 m), and exactly as 16-bit tenths of a millimetre.
  cv::Mat h(n, n, CV_32F, const_cast<float*>(obs.height.data())), h8, hc, rgb;
  h.convertTo(h8, CV_8U, 255.0 / 0.1);
  cv::applyColorMap(h8, hc, cv::COLORMAP_VIRIDIS);
  cv::cvtColor(hc, rgb, cv::COLOR_BGR2RGB);
  writePng8(base + "height.png", n, n, 3, rgb.data);
  cv::Mat h16;
  h.convertTo(h16, CV_16U, 1e4);
  writePng16(base + "height_1e-4m.png", n, n, reinterpret_cast<const uint16_t*>(h16.data));
  writePng8(base + "mask.png", n, n, 1, obs.mask.data());
  cv::Mat m(n, n, CV_8U, const_cast<uint8_t*>(obs.mask.data())), mv, mc;
  m.convertTo(mv, CV_8U, 23.0);
  cv::applyColorMap(mv, mc, cv::COLORMAP_JET);
  mc.setTo(cv::Scalar(0, 0, 0), m == 0);
  cv::cvtColor(mc, rgb, cv::COLOR_BGR2RGB);
  writePng8(base + "mask_vis.png", n, n, 3, rgb.data);
}

}  // namespace experiments
