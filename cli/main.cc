// umv: the LineRides-CPU command line, a table of verbs (cli/verbs.h, one file each): sim,
// params, guideline, train, eval, report, replay, export, serve, client, drive, security.
// Exit codes: 0 success, 1 runtime failure (e.g. a simulation blow-up), 2 bad input
// (unknown option, malformed or out-of-range file).
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cstdio>
#include <string>

#include "rl/distributed.h"
#include "umv_model/params.h"
#include "verbs.h"

static int Run(int argc, char** argv) {
  CLI::App app{"LineRides-CPU: line-guided stunts for the UMV bicycle robot, on a CPU"};
  app.require_subcommand(1);

  int exit_code = kExitOk;
  AddSimCommand(app, exit_code);
  AddParamsCommand(app, exit_code);
  AddGuidelineCommand(app, exit_code);
  AddExportCommand(app);
  AddTrainCommand(app);
  AddEvalCommand(app);
  AddReportCommand(app);
  AddReplayCommand(app);
  AddServeCommand(app);
  AddSecurityCommand(app);
  AddDriveCommand(app);
  AddClientCommand(app, exit_code);

  // one try for parsing and running: verbs with callbacks throw out of app.parse()
  try {
    app.parse(argc, argv);
    return exit_code;
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  } catch (const umv::ParamError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    // data-parallel: one rank that cannot go on ends the job, or the others wait forever
    if (rl::Communicator::World().distributed()) rl::Communicator::World().Abort(e.what());
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitFailure;
  }
  return kExitFailure;
}

// Under mpirun (rl/distributed.h) `umv train`, `umv eval` and `umv report` run on every rank
// (training data-parallel, evaluation episodes spread and gathered), rank 0 alone printing
// and writing; any other verb runs on rank 0 alone.
int main(int argc, char** argv) {
  rl::InitDistributed(argc, argv);
  const rl::Communicator& world = rl::Communicator::World();
  int code = kExitOk;
  if (!world.distributed()) {
    code = Run(argc, argv);
  } else {
    const std::string verb = argc >= 2 ? argv[1] : "";
    const bool every_rank = verb == "train" || verb == "eval" || verb == "report";
    if (world.rank() != 0 && every_rank && std::freopen("/dev/null", "w", stdout) == nullptr) return kExitFailure;
    if (world.rank() == 0 || every_rank) code = Run(argc, argv);
  }
  rl::FinalizeDistributed();
  return code;
}
