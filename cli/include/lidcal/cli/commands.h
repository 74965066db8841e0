// The `lidcal` subcommands as typed command structs and Run functions
// (STYLE.md rule 1: main only parses flags; tests call these directly).
// Each Run function writes its report to `out`, warnings to `err`, and returns
// an ExitCode; problems with inputs are thrown as InputError/OutputError and
// turned into one line and an exit code by RunGuarded.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "lidcal/core/error.h"

namespace lidcal::cli {

// lidcal check SESSION.json | lidcal check --image FILE...
// Loads and validates a session manifest (decoding every image it names) or
// individual images, and prints what they hold.
struct CheckCommand {
  std::string session;              // manifest path, or empty with `images`
  std::vector<std::string> images;  // image paths (--image)
  std::int64_t max_pixels = 100'000'000;
};
ExitCode RunCheck(const CheckCommand& command, std::ostream& out, std::ostream& err);

// Runs `body`, printing "lidcal <name>: <one-line reason>" to `err` for an
// InputError (exit 3), OutputError (4) or any other exception (70).
int RunGuarded(const std::string& name, std::ostream& err, const std::function<ExitCode()>& body);

}  // namespace lidcal::cli
