// lidcal: the command-line front end. It only parses flags into command structs
// and calls the Run functions of lidcal::cli (STYLE.md rule 1).
#include <iostream>

#include <CLI/CLI.hpp>

#include "lidcal/cli/commands.h"
#include "lidcal/core/version.h"

int main(int argc, char** argv) {
  using lidcal::ExitCode;
  CLI::App app{"lidcal " + std::string(lidcal::kVersion) +
               ": eyelid rig calibration from head-fixed gaze photos (board scale, lid "
               "measurement, muscle fit). Exit codes: 0 ok, 2 usage, 3 invalid input, 4 output "
               "failed, 5 not measurable, 70 internal error."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(lidcal::kVersion));

  lidcal::cli::CheckCommand check;
  CLI::App* check_app = app.add_subcommand(
      "check",
      "Load and validate a session manifest (session.json) and every photo it names, and print "
      "what it holds; or, with --image, load single photos.");
  check_app->add_option("session", check.session, "Session manifest (session.json)");
  check_app->add_option("--image", check.images, "Photo(s) to load instead of a manifest");
  check_app->add_option("--max-pixels", check.max_pixels,
                        "Largest accepted image in pixels (default 100000000)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : static_cast<int>(ExitCode::kUsage);
  }

  if (check_app->parsed()) {
    if (check.session.empty() == check.images.empty()) {
      std::cerr << "lidcal check: give a session manifest or --image FILE..., not both\n";
      return static_cast<int>(ExitCode::kUsage);
    }
    return lidcal::cli::RunGuarded(
        "check", std::cerr, [&] { return lidcal::cli::RunCheck(check, std::cout, std::cerr); });
  }
  return static_cast<int>(ExitCode::kUsage);
}
