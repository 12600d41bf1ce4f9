// riskplan: replay and validate scenario files. Parses arguments; the work is in the library
// (riskplan/sim/commands.h).

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>

#include "riskplan/core/version.h"
#include "riskplan/sim/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"riskplan: risk-aware motion planning in partially known environments"};
  app.set_version_flag("--version", riskplan::versionString());
  app.require_subcommand(1);

  riskplan::ReplayCommandOptions replay;
  const char* script = std::getenv("RISKPLAN_PLOT_SCRIPT");
  replay.plot_script = script ? script : RISKPLAN_PLOT_SCRIPT;
  bool no_plots = false;
  bool risk_off = false;
  CLI::App* replay_cmd = app.add_subcommand("replay", "run a scenario's episode and write its outputs");
  replay_cmd->add_option("scenario", replay.scenario_path, "scenario YAML file")->required();
  replay_cmd->add_option("--out", replay.out_dir, "output directory")->required();
  replay_cmd->add_flag("--force", replay.force, "overwrite riskplan's outputs in an existing directory");
  replay_cmd->add_flag("--quiet", replay.quiet, "no progress output");
  replay_cmd->add_flag("--no-plots", no_plots, "write data only, no figures");
  replay_cmd->add_flag("--no-risk", risk_off, "plan risk-unaware (ignore risk.enabled)");

  std::string validate_path;
  CLI::App* validate_cmd = app.add_subcommand("validate", "check a scenario file without running it");
  validate_cmd->add_option("scenario", validate_path, "scenario YAML file")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }
  if (*replay_cmd) {
    replay.plots = !no_plots;
    if (risk_off) replay.risk_enabled = false;
    return riskplan::replayCommand(replay, std::cout, std::cerr);
  }
  return riskplan::validateCommand(validate_path, std::cout, std::cerr);
}
