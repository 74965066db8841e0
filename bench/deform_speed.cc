// Deformer speed on the 30,000-vertex sample mesh with four muscles, writing the
// whole deformed vertex buffer each frame, side by side with (a) the direct
// per-frame evaluation of MODEL.md 3.5-3.7 for every vertex and (b) a plain
// copy of the vertex buffer (the memory-bound limit). items_per_second = frames
// per second. Also the time of one session's fit (8 observations, 4 muscles).
#include <benchmark/benchmark.h>

#include <cstring>

#include "lidcal/core/json_io.h"
#include "lidcal/fit/deformer.h"
#include "lidcal/fit/fit.h"
#include "lidcal/render/sample_rig.h"

using namespace lidcal;

namespace {

struct Setup {
  fit::ObjMesh mesh;
  fit::RigDefinition def;
  std::vector<fit::Observation> obs;
  fit::Rig rig;
};

const Setup& Get() {
  static const Setup s = [] {
    Setup out;
    const render::SampleRig sample = render::MakeSampleRig();
    out.mesh = fit::ParseObj(sample.obj, "face.obj");
    const Json def = Json::parse(DumpJson(sample.rig_definition));
    out.def = fit::ParseRigDefinition(JsonView(def, "rig_def.json"));
    const std::pair<const char*, std::pair<double, double>> table[] = {
        {"left_upper", {1.8, -2.9}},
        {"right_upper", {2.1, -3.0}},
        {"left_lower", {1.2, -1.5}},
        {"right_lower", {0.8, -1.4}}};
    for (const auto& [name, d] : table) {
      for (const auto& [g, dy] : {std::make_pair(15.0, d.first), std::make_pair(-15.0, d.second)}) {
        fit::Observation o;
        o.muscle = name;
        o.gaze_deg = g;
        o.d_mm = {0, dy};
        o.has_x = false;
        out.obs.push_back(o);
      }
    }
    out.rig = fit::FitRig(out.def, out.obs).rig;
    return out;
  }();
  return s;
}

void BM_Deform_PrecomputedFields(benchmark::State& state) {
  const Setup& s = Get();
  const fit::Deformer deformer(s.rig, s.mesh.positions);
  std::vector<float> out(s.mesh.positions.size());
  double gaze = -15;
  for (auto _ : state) {
    deformer.Deform(gaze, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    gaze = gaze >= 15 ? -15 : gaze + 0.37;
  }
  state.SetItemsProcessed(state.iterations());
  size_t moved = 0;
  for (size_t n : deformer.MovedVertexCounts()) moved += n;
  state.counters["moved_vertex_entries"] = static_cast<double>(moved);
  state.counters["vertices"] = static_cast<double>(s.mesh.vertex_count());
}

void BM_Deform_DirectEvaluation(benchmark::State& state) {
  const Setup& s = Get();
  std::vector<float> out(s.mesh.positions.size());
  double gaze = -15;
  for (auto _ : state) {
    fit::DeformDirect(s.rig, s.mesh.positions, gaze, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    gaze = gaze >= 15 ? -15 : gaze + 0.37;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_PlainCopyOfVertexBuffer(benchmark::State& state) {
  const Setup& s = Get();
  std::vector<float> out(s.mesh.positions.size());
  for (auto _ : state) {
    std::memcpy(out.data(), s.mesh.positions.data(), out.size() * sizeof(float));
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FitSession(benchmark::State& state) {
  const Setup& s = Get();
  for (auto _ : state) {
    fit::FitResult r = fit::FitRig(s.def, s.obs);
    benchmark::DoNotOptimize(r.ok);
  }
}

}  // namespace

BENCHMARK(BM_Deform_PrecomputedFields);
BENCHMARK(BM_Deform_DirectEvaluation)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlainCopyOfVertexBuffer);
BENCHMARK(BM_FitSession)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
