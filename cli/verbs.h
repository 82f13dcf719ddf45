// The umv verbs, one file each (a table: cli/main.cc registers them all). Their work runs in
// CLI11 callbacks inside parse(); verbs that end with a code other than success set
// `exit_code`. Exit codes: 0 success, 1 runtime failure (e.g. a simulation blow-up), 2 bad
// input (unknown option, malformed or out-of-range file).
#pragma once

#include <CLI/CLI.hpp>

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

void AddSimCommand(CLI::App& app, int& exit_code);        // sim_cmd.cc
void AddParamsCommand(CLI::App& app, int& exit_code);     // files_cmd.cc
void AddGuidelineCommand(CLI::App& app, int& exit_code);  // files_cmd.cc
void AddTrajoptCommand(CLI::App& guideline);              // trajopt_cmd.cc
void AddExportCommand(CLI::App& app);                     // export_cmd.cc
void AddTrainCommand(CLI::App& app);                      // train_cmd.cc
void AddEvalCommand(CLI::App& app);                       // eval_cmd.cc
void AddReportCommand(CLI::App& app);                     // report_cmd.cc
void AddReplayCommand(CLI::App& app);                     // replay_cmd.cc
void AddSecurityCommand(CLI::App& app);                   // security_cmd.cc
void AddServeCommand(CLI::App& app);                      // serve_cmd.cc
void AddDriveCommand(CLI::App& app);                      // drive_cmd.cc
void AddClientCommand(CLI::App& app, int& exit_code);     // client_cmd.cc
