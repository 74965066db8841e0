// The sample rig: a procedurally generated eye-region face mesh (a grid of
// cols × rows vertices in quads with UVs, lids shaped around two eyeballs) and a rig definition
// placing the four lid muscles as in the thesis (eye muscle model, MODEL.md §4).
// Mesh frame (DESIGN.md): x toward the image right (the subject's left), y up,
// z toward the camera, mm; the right eye's centre at (-31.5, 0, 0).
#pragma once

#include <string>

#include "lidcal/core/json_io.h"

namespace lidcal::render {

struct SampleRig {
  std::string obj;             // face.obj
  OrderedJson rig_definition;  // rig_def.json (names "face.obj" as its mesh)
};

// Deterministic. The default grid has 30,000 vertices.
SampleRig MakeSampleRig(int cols = 200, int rows = 150);

// The mesh's surface height z (mm) at (x, y).
double SampleFaceZ(double x, double y);

}  // namespace lidcal::render
