// Each subcommand registers itself on the app; a thrown exception becomes a
// one-line "relnav: error: ..." and exit code 2 in main().
#pragma once

#include <CLI/CLI.hpp>

namespace relnav::cli {

// The whole command line after main's process set-up: parses argv, runs the
// subcommand, and turns every error into one "relnav: error: ..." line on
// stderr; returns the exit status (0, 2 for an error, or the command's own).
int run_cli(int argc, char** argv);
// Every subcommand below, on `app` (what run_cli parses with).
void add_commands(CLI::App& app);

void add_env2d_command(CLI::App& app);
void add_scene3d_command(CLI::App& app);
void add_env3d_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_sweep_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_attention_command(CLI::App& app);
void add_record_command(CLI::App& app);

}  // namespace relnav::cli
