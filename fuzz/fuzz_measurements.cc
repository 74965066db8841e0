// libFuzzer target: the measurements reader the fit and validate commands use
// (displacements, sigmas, nulls), for fit and validation roles.
// Expected outcome for bad input: lidcal::InputError; anything else is a bug.
#include <cstdint>
#include <string>

#include "lidcal/core/error.h"
#include "lidcal/core/json_io.h"
#include "lidcal/fit/fit.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const lidcal::Json doc =
        lidcal::ParseJsonDocument(bytes, "measurements.json", "lidcal.measurements", 1);
    const lidcal::JsonView root(doc, "measurements.json");
    (void)lidcal::fit::ReadObservations(root, false);
    (void)lidcal::fit::ReadObservations(root, true);
  } catch (const lidcal::InputError&) {
  }
  return 0;
}
