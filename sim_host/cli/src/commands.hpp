#pragma once
// The subcommands of ivpf-sim. Each lives in its own cmd_*.cpp and registers itself on the app;
// its callback sets the process exit code through `exit_code`.
#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sim::cli {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the run itself failed (e.g. a scenario did not arrive)
inline constexpr int kExitUsage = 2;     // bad command line or malformed input

// The `--set NAME=NUMBER` options (run, sweep) as (name, value) pairs, in order. False, with a
// message naming `command` on stderr, unless every NAME is non-empty and every NUMBER a whole
// finite number. (The names are checked where they are applied.)
bool parse_set_options(const char* command, const std::vector<std::string>& options,
                       std::vector<std::pair<std::string, double>>& out);

// A subcommand `name` over one Options (shared with its callback): the callback sets `exit_code`
// to run(options). The caller adds the options and flags to `app`.
template <typename Options>
struct Command {
  CLI::App* app;
  std::shared_ptr<Options> options;
};
template <typename Options, typename Run>
Command<Options> add_command(CLI::App& parent, int& exit_code, const std::string& name, Run run,
                             const std::string& description) {
  auto options = std::make_shared<Options>();
  CLI::App* app = parent.add_subcommand(name, description);
  app->callback([options, run, &exit_code]() { exit_code = run(*options); });
  return {app, options};
}

// --can IFACE of the subcommands on a CAN bus (drives, sensor, e2e): the SocketCAN interface,
// its default shown in --help.
inline CLI::Option* add_can_option(CLI::App& app, std::string& can) {
  return app.add_option("--can", can, "CAN interface")->capture_default_str();
}

void add_fk_command(CLI::App& app, int& exit_code);
void add_ik_command(CLI::App& app, int& exit_code);
void add_run_command(CLI::App& app, int& exit_code);  // in-process simulator
void add_paper_command(CLI::App& app, int& exit_code);  // the paper's experiments
void add_sweep_command(CLI::App& app, int& exit_code);  // randomized sweep
void add_distance_command(CLI::App& app, int& exit_code);  // shape distances
void add_drives_command(CLI::App& app, int& exit_code);  // CAN stand-ins
void add_sensor_command(CLI::App& app, int& exit_code);
void add_e2e_command(CLI::App& app, int& exit_code);  // end to end over CAN
void add_lateness_command(CLI::App& app, int& exit_code);  // this machine's wake-up lateness

}  // namespace sim::cli
