// libFuzzer target: the OBJ reader of lidcal place and the placement on what it
// reads. Expected outcome for bad input: lidcal::InputError, or a placement
// that is not ok with a reason; anything else is a bug.
#include <cstdint>
#include <string>

#include "lidcal/core/error.h"
#include "lidcal/place/mesh_topology.h"
#include "lidcal/place/place.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const lidcal::place::MeshTopology mesh = lidcal::place::ParseObjTopology(bytes, "face.obj");
    (void)lidcal::place::PlaceMuscles(mesh, nullptr, "face.obj");
  } catch (const lidcal::InputError&) {
  }
  return 0;
}
