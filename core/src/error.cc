#include "lidcal/core/error.h"

#include <utility>

namespace lidcal {
namespace {

std::string Compose(const std::string& file, const std::string& field, const std::string& message) {
  std::string out = file.empty() ? std::string("<input>") : file;
  if (!field.empty()) out += ": " + field;
  out += ": " + message;
  return OneLine(out);
}

}  // namespace

InputError::InputError(std::string file, std::string field, const std::string& message)
    : std::runtime_error(Compose(file, field, message)),
      file_(std::move(file)),
      field_(std::move(field)) {}

OutputError::OutputError(std::string file, const std::string& message)
    : std::runtime_error(Compose(file, "", message)), file_(std::move(file)) {}

std::string OneLine(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool last_space = false;
  for (char c : text) {
    const bool space = c == '\n' || c == '\r' || c == '\t';
    if (space) {
      if (!last_space && !out.empty()) out += ' ';
      last_space = true;
      continue;
    }
    out += c;
    last_space = c == ' ';
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace lidcal
