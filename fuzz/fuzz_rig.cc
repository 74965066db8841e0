// libFuzzer target: the fitted rig loader (rig.json: muscles, tables, units,
// head axes). Expected outcome for bad input: lidcal::InputError; anything
// else is a bug.
#include <cstdint>
#include <string>

#include "lidcal/core/error.h"
#include "lidcal/core/json_io.h"
#include "lidcal/fit/rig.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const lidcal::Json doc = lidcal::ParseJsonDocument(bytes, "rig.json", "lidcal.rig", 1);
    const lidcal::fit::Rig rig = lidcal::fit::ParseRig(lidcal::JsonView(doc, "rig.json"));
    for (const auto& m : rig.muscles) (void)lidcal::fit::Rig::K(m, 7.5);
  } catch (const lidcal::InputError&) {
  }
  return 0;
}
