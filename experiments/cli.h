// Helpers shared by the subcommands: common flags, config resolution, output folders, images.
#pragma once

#include <cxxopts.hpp>
#include <string>
#include <vector>

#include "experiments/config.h"
#include "sim/observation.h"

namespace experiments {

/// Adds --config, --set, --seed, --verbose and --help.
void addCommonOptions(cxxopts::Options& opts);

/// Parses argv; prints help and returns false when --help was given.
bool parseOrHelp(cxxopts::Options& opts, int argc, char** argv, cxxopts::ParseResult& out);

/// The configuration from --config / --set (and --seed when given); sets the log level.
Config resolveConfig(const cxxopts::ParseResult& args);

/// The configuration, as resolveConfig, for a run writing into --out: the folder is created
/// and the resolved configuration written there (config.json); `out` receives its path.
Config startRun(const cxxopts::ParseResult& args, std::string& out);

/// A verb of a subcommand with verbs (`moretree sim render`).
struct Verb {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  ///< argv[0] is the verb
};

/// Runs the verb named by argv[1] (argv[0] is the subcommand), or prints the usage.
int dispatchVerbs(const std::string& command, const std::vector<Verb>& verbs, int argc,
                  char** argv);

/// Splits "a,b,c" at the commas, dropping empty items.
std::vector<std::string> splitList(const std::string& text);

/// Parses "1,2,4" into integers; throws naming the flag.
std::vector<int> parseIntList(const std::string& text, const std::string& flag);

/// Parses "a,b,c,d" into numbers; throws naming the flag.
std::vector<double> parseDoubleList(const std::string& text, const std::string& flag);

/// Parses "5-11" (or "7") into [lo, hi]; throws naming the flag.
std::pair<int, int> parseRange(const std::string& text, const std::string& flag);

/// Creates `dir` (and parents); throws naming it on failure.
void makeOutputDir(const std::string& dir);

/// Writes, with the given name prefix: color.png (RGB8), height.png (false colour, 0 to
/// 0.1 m), height_1e-4m.png (16-bit, tenths of a millimetre), mask.png (object id per pixel:
/// 0 none, 1 target, 2 ...) and mask_vis.png (false colour).
void writeObservation(const sim::Observation& obs, const std::string& dir,
                      const std::string& prefix = "");

/// "moretree <command> argv[0] argv[1] ...": the command line of a verb, for the records.
std::string commandLine(const std::string& command, int argc, char** argv);

/// Writes text to a file (creating its folder); throws naming the path on failure.
void writeText(const std::string& path, const std::string& text);

/// The machine's host name ("unknown" if it cannot be read), for the records.
std::string hostName();

/// The value of the required flag --`flag`, which must name an existing file; otherwise an
/// error naming the flag (and the path).
std::string requireExistingFile(const cxxopts::ParseResult& args, const std::string& flag);

}  // namespace experiments
