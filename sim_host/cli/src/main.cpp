// ivpf-sim: the host-side tool of the IVPF arm controller (kinematics queries, distances,
// the simulator and the paper's experiments, the CAN stand-ins).
#include <cstdio>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "ivpf-sim: host tools for the IVPF controller of the Kinova J2N6S200.\n"
      "Run `ivpf-sim COMMAND --help` for the options of each command."};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Print help for every command");
  int exit_code = sim::cli::kExitOk;
  sim::cli::add_fk_command(app, exit_code);
  sim::cli::add_ik_command(app, exit_code);
  sim::cli::add_run_command(app, exit_code);
  sim::cli::add_paper_command(app, exit_code);
  sim::cli::add_sweep_command(app, exit_code);
  sim::cli::add_distance_command(app, exit_code);
  sim::cli::add_drives_command(app, exit_code);
  sim::cli::add_sensor_command(app, exit_code);
  sim::cli::add_e2e_command(app, exit_code);
  sim::cli::add_lateness_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ivpf-sim: error: %s\n", e.what());
    std::fprintf(stderr, "Run with --help for usage.\n");
    return sim::cli::kExitUsage;
  }
  return exit_code;
}
