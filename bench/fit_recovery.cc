// k recovery on noisy synthetic displacements: for the sample rig's right upper
// muscle, displacements k_true · a · v at its feature point plus Gaussian noise
// (σ per component), several photos per angle; over many trials, the bias and
// spread of the fitted k against the truth, and the mean k_sigma Ceres reports
// next to the spread (they should agree). Prints a table.
#include <cmath>
#include <cstdio>
#include <random>

#include "lidcal/fit/fit.h"
#include "lidcal/render/sample_rig.h"

using namespace lidcal;

int main() {
  const render::SampleRig sample = render::MakeSampleRig(40, 30);
  const Json def_json = Json::parse(DumpJson(sample.rig_definition));
  const fit::RigDefinition full = fit::ParseRigDefinition(JsonView(def_json, "rig_def.json"));
  fit::RigDefinition def;
  def.muscles = {full.muscles[0]};
  const fit::MuscleDef& m = def.muscles[0];
  const Eigen::Vector2d f = fit::MuscleField(m.geometry, m.feature_point).head<2>();
  const double k_true = 2.8;
  std::printf("muscle %s, field at feature point (%.3f, %.3f), k_true %.2f\n\n", m.name.c_str(),
              f[0], f[1], k_true);
  std::printf(
      "| noise sigma mm | photos per angle | trials | bias | spread | mean k_sigma | k_sigma / "
      "spread |\n|---|---|---|---|---|---|---|\n");
  std::mt19937 rng(11);
  for (double sigma : {0.02, 0.05, 0.1}) {
    for (int photos : {1, 3, 5}) {
      std::normal_distribution<double> noise(0, sigma);
      const int trials = 2000;
      double sum = 0, sum2 = 0, sum_sigma = 0;
      for (int t = 0; t < trials; ++t) {
        std::vector<fit::Observation> obs;
        for (int i = 0; i < photos; ++i) {
          fit::Observation o;
          o.muscle = m.name;
          o.gaze_deg = 15;
          o.d_mm = k_true * f + Eigen::Vector2d(noise(rng), noise(rng));
          o.sigma_mm = {sigma, sigma};
          obs.push_back(o);
        }
        const fit::FitResult r = fit::FitRig(def, obs);
        const fit::TableRow& row = r.rig.muscles[0].table[1];
        sum += row.k;
        sum2 += row.k * row.k;
        sum_sigma += row.k_sigma;
      }
      const double mean = sum / trials, spread = std::sqrt(sum2 / trials - mean * mean);
      std::printf("| %.2f | %d | %d | %+.5f | %.5f | %.5f | %.3f |\n", sigma, photos, trials,
                  mean - k_true, spread, sum_sigma / trials, sum_sigma / trials / spread);
    }
  }
  return 0;
}
