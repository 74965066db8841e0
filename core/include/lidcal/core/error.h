// Errors and exit codes shared by every lidcal stage.
//
// STYLE.md rule 4: exceptions for broken contracts, results for outcomes. An
// unreadable file or a malformed field is an InputError naming the file and the
// field; a file that cannot be written is an OutputError. Outcomes such as
// "board not found" or "eye closed" are not errors: stages return them as
// results with a reason.
#pragma once

#include <stdexcept>
#include <string>

namespace lidcal {

// Process exit codes of the `lidcal` executable (documented in README.md).
enum class ExitCode : int {
  kOk = 0,
  kUsage = 2,          // bad command line (unknown flag, missing argument)
  kInvalidInput = 3,   // an input file is missing, unreadable or malformed
  kOutputFailed = 4,   // an output file or folder could not be written
  kNotMeasurable = 5,  // inputs valid, but the stage could not produce a result
  kInternal = 70,      // a bug: please report it
};

// An input that cannot be used. what() is one line:
//   "<file>: <field>: <message>"   or   "<file>: <message>" when there is no field.
// `field` is a JSON path such as "images[2].gaze_deg".
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string field, const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::string field_;
};

// An output that could not be written. what() is "<file>: <message>".
class OutputError : public std::runtime_error {
 public:
  OutputError(std::string file, const std::string& message);
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// Folds a message onto one line (newlines and tabs become spaces) so that every
// error the CLI prints is exactly one line.
std::string OneLine(const std::string& text);

}  // namespace lidcal
