// `moretree config show|keys`: the resolved configuration and every key with its meaning.
#include <iostream>

#include "experiments/cli.h"
#include "experiments/commands.h"

namespace experiments {

int runConfig(int argc, char** argv) {
  cxxopts::Options opts("moretree config",
                        "config show: print the resolved configuration as JSON; "
                        "config keys: list every key with its default, meaning and range");
  opts.add_options()("verb", "show or keys", cxxopts::value<std::string>()->default_value("show"));
  opts.parse_positional({"verb"});
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const std::string verb = args["verb"].as<std::string>();
  if (verb == "keys") {
    std::cout << describeConfig();
    return 0;
  }
  if (verb != "show") throw std::invalid_argument("moretree config: unknown verb '" + verb + "'");
  std::cout << configToJson(resolveConfig(args));
  return 0;
}

}  // namespace experiments
