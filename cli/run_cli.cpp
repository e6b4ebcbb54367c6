#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "cli/commands.h"
#include "policy/torch_runtime.h"
#include "sim/base/stop_signals.h"
#include "sim/task/config_values.h"

namespace relnav::cli {

namespace {
// An error line's bound: long enough for two paths and the reason, short
// enough that a hostile value cannot flood the terminal.
constexpr size_t kErrorLineBytes = 2000;
}  // namespace

void add_commands(CLI::App& app) {
  app.require_subcommand(1);
  add_env2d_command(app);
  add_scene3d_command(app);
  add_env3d_command(app);
  add_train_command(app);
  add_eval_command(app);
  add_sweep_command(app);
  add_report_command(app);
  add_attention_command(app);
  add_record_command(app);
}

int run_cli(int argc, char** argv) {
  relnav::quiet_known_warnings();
  CLI::App app{"relnav: relational object search simulator and learning stack"};
  add_commands(app);
  std::string known;
  bool is_command = false;
  for (const CLI::App* c : app.get_subcommands({})) {
    known += (known.empty() ? "" : ", ") + c->get_name();
    is_command |= argc > 1 && c->get_name() == argv[1];
  }
  if (argc > 1 && argv[1][0] != '-' && !is_command) {
    std::fprintf(stderr, "relnav: error: unknown command '%s' (commands: %s)\n", relnav::printable(argv[1]).c_str(),
                 known.c_str());
    return 2;
  }
  // train and sweep unblock SIGINT/SIGTERM once their handlers are in place;
  // every other command keeps the default, from now on.
  const bool handles_stops = argc > 1 && (std::string(argv[1]) == "train" || std::string(argv[1]) == "sweep");
  if (!handles_stops) set_stop_signals_blocked(false);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command that reported its own outcome
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "relnav: error: %s (see relnav --help)\n", relnav::printable(msg, kErrorLineBytes).c_str());
    return 2;
  } catch (const std::exception& e) {
    // Paths and values inside the message may hold control characters: one line whatever they are.
    std::fprintf(stderr, "relnav: error: %s\n", relnav::printable(e.what(), kErrorLineBytes).c_str());
    return 2;
  }
  // A result printed to a full disk or a closed file is not a result.
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "relnav: error: cannot write standard output: %s\n",
                 errno ? std::strerror(errno) : "write error");
    return 2;
  }
  return 0;
}

}  // namespace relnav::cli
