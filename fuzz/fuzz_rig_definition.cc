// libFuzzer target: the rig definition loader (muscle geometry checks).
// Expected outcome for bad input: lidcal::InputError; anything else is a bug.
#include <cstdint>
#include <string>

#include "lidcal/core/error.h"
#include "lidcal/core/json_io.h"
#include "lidcal/fit/rig.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const lidcal::Json doc =
        lidcal::ParseJsonDocument(bytes, "rig_def.json", "lidcal.rig_definition", 1);
    (void)lidcal::fit::ParseRigDefinition(lidcal::JsonView(doc, "rig_def.json"));
  } catch (const lidcal::InputError&) {
  }
  return 0;
}
