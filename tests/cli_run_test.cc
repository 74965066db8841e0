// `lidcal run` through the real binary: a rendered session naming a rig
// definition gives every output and a self-contained report; a broken session
// stops at the failing stage and keeps what was written before it. When
// Debian's chromium is installed, the report is rendered headless: the
// screenshot must not be blank and the page must log no console error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

class RunCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const std::string render = testing::Env("LIDCAL_RENDER_BIN");
    RunResult r = RunBinary(render, {"--sample-rig", "-o", P("rig")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = RunBinary(render, {"-o", P("s"), "--px-per-mm", "10", "--seed", "5", "--supersamples", "13",
                           "--rig-definition", "../rig/rig_def.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string P(const std::string& name) { return (*dir_ / name).string(); }
  static testing::TempDir* dir_;
};
testing::TempDir* RunCli::dir_ = nullptr;

TEST_F(RunCli, SessionToRigWithReport) {
  const RunResult r = RunBinary(testing::Env("LIDCAL_BIN"), {"run", P("s"), "-o", P("out")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"calibration.json", "measurements.json", "rig.json", "validation.json",
                        "report.html", "overlays/gaze_000_lids.png", "overlays/board_board.png",
                        "export/rig_morphs.glb", "export/driver_curves.csv"})
    EXPECT_TRUE(std::filesystem::exists(*dir_ / "out" / f)) << f;
  const auto rig = nlohmann::json::parse(testing::ReadFile(P("out/rig.json")));
  EXPECT_EQ(rig["muscles"].size(), 4u);
  EXPECT_TRUE(rig["provenance"]["inputs_sha256"].contains("measurements.json"));
  const std::string html = testing::ReadFile(P("out/report.html"));
  for (const char* needle :
       {"<!DOCTYPE html>", "Scale (board)", "Gaze photos", "Displacements", "Table 4.2", "k(θ)",
        "<svg", "Validation", "Warnings", "data:image/jpeg;base64,"})
    EXPECT_NE(html.find(needle), std::string::npos) << needle;
  // The validation headline is the table's: dy and dx apart, each the RMS of
  // the comparisons validation.json holds.
  const auto val = nlohmann::json::parse(testing::ReadFile(P("out/validation.json")));
  double ss_dy = 0, ss_dx = 0;
  int n = 0, n_dx = 0;
  for (const auto& c : val["comparisons"]) {
    const double pdy = c["predicted_mm"][1].get<double>() - c["measured_mm"][1].get<double>();
    ss_dy += pdy * pdy;
    ++n;
    if (c["measured_mm"][0].is_null()) continue;
    const double pdx = c["predicted_mm"][0].get<double>() - c["measured_mm"][0].get<double>();
    ss_dx += pdx * pdx;
    ++n_dx;
  }
  ASSERT_GT(n, 0);
  char headline[200];
  std::snprintf(headline, sizeof headline, "over the %d comparisons below: vertical <b>%.3f mm</b>",
                n, std::sqrt(ss_dy / n));
  EXPECT_NE(html.find(headline), std::string::npos) << headline;
  if (n_dx > 0) {
    std::snprintf(headline, sizeof headline, "horizontal %.3f mm", std::sqrt(ss_dx / n_dx));
    EXPECT_NE(html.find(headline), std::string::npos) << headline;
  }
  // Each dy error sits beside its tolerance, twice the measured σ_y and the
  // measure stage's 0.05 mm in quadrature, with a mark; the headline counts them.
  const auto meas = nlohmann::json::parse(testing::ReadFile(P("out/measurements.json")));
  int within = 0;
  for (const auto& c : val["comparisons"]) {
    const std::string source = c["source"].get<std::string>();  // "displacements[i]"
    const size_t i = std::stoul(source.substr(source.find('[') + 1));
    const double sigma =
        meas["displacements"][i][c["muscle"].get<std::string>() + "_sigma_mm"][1].get<double>();
    const double tol = 2 * std::sqrt(sigma * sigma + 0.05 * 0.05);
    const double err = c["predicted_mm"][1].get<double>() - c["measured_mm"][1].get<double>();
    within += std::abs(err) <= tol;
    char row[160];
    std::snprintf(row, sizeof row, "<td>%.3f</td><td>%.3f</td><td class=l><span class=%s", err, tol,
                  std::abs(err) <= tol ? "ok>✓ within" : "warn>✗ look");
    EXPECT_NE(html.find(row), std::string::npos) << row;
  }
  std::snprintf(headline, sizeof headline, "%d of %d dy errors within their tolerance", within, n);
  EXPECT_NE(html.find(headline), std::string::npos) << headline;
  // The board photo's fit RMS beside its 0.5 px tolerance; the fit's dy
  // residual RMS (rig.json's residuals) apart from dx.
  const auto cal = nlohmann::json::parse(testing::ReadFile(P("out/calibration.json")));
  for (const auto& im : cal["images"]) {
    char caption[120];
    std::snprintf(caption, sizeof caption, "RMS %.3f px (tolerance 0.5 px) <span class=%s",
                  im["reprojection_rms_px"].get<double>(),
                  im["reprojection_rms_px"].get<double>() <= 0.5 ? "ok" : "warn");
    EXPECT_NE(html.find(caption), std::string::npos) << caption;
  }
  double ss_res = 0;
  for (const auto& res : rig["fit"]["residuals"])
    ss_res += std::pow(res["residual_mm"][1].get<double>(), 2);
  std::snprintf(headline, sizeof headline, "vertical <b>%.3f mm</b> (tolerance",
                std::sqrt(ss_res / static_cast<double>(rig["fit"]["residuals"].size())));
  EXPECT_NE(html.find(headline), std::string::npos) << headline;
  // The overlay legend names the colours drawn.
  EXPECT_NE(html.find("yellow: lower margin"), std::string::npos);
  EXPECT_NE(html.find("magenta □: canthi"), std::string::npos);
  // Self-contained: nothing fetched from anywhere.
  EXPECT_EQ(html.find("http:"), std::string::npos);
  EXPECT_EQ(html.find("https:"), std::string::npos);
  EXPECT_EQ(html.find("src=\"/"), std::string::npos);

  const char* chromium = "/usr/bin/chromium";
  if (!std::filesystem::exists(chromium))
    GTEST_SKIP() << "chromium not installed: report not rendered";
  const std::string shot = P("shot.png");
  const RunResult c =
      RunBinary(chromium, {"--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           "--enable-logging=stderr", "--v=0", "--window-size=1280,2400",
                           "--screenshot=" + shot, "file://" + P("out/report.html")});
  ASSERT_TRUE(std::filesystem::exists(shot)) << c.err;
  EXPECT_EQ(c.err.find(":CONSOLE("), std::string::npos) << c.err;
  // Not blank: the screenshot has more than a handful of distinct grey levels.
  const RunResult check = RunBinary(testing::Env("LIDCAL_BIN"), {"check", "--image", shot});
  EXPECT_EQ(check.exit_code, 0) << check.err;
  const std::string png = testing::ReadFile(shot);
  EXPECT_GT(png.size(), 50'000u);  // a blank 1280x2400 PNG compresses to a few kB
}

// The report's CG eye beside every photo's eye, aligned by the board plane and
// the 0° tips, with the head moving between shots: each predicted tip lies
// from the measured one by the validation's dy error (and on it at 0°); and a
// displacement-against-gaze plot per lid with the prediction and the
// validation points.
TEST_F(RunCli, ReportShowsTheCgEyeBesideEachPhoto) {
  const RunResult rr =
      RunBinary(testing::Env("LIDCAL_RENDER_BIN"),
                {"-o", P("hm"), "--px-per-mm", "12", "--seed", "7", "--supersamples", "13",
                 "--head-motion-mm", "0.6", "--rig-definition", "../rig/rig_def.json"});
  ASSERT_EQ(rr.exit_code, 0) << rr.err;
  const RunResult r = RunBinary(testing::Env("LIDCAL_BIN"), {"run", P("hm"), "-o", P("out_hm")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = testing::ReadFile(P("out_hm/report.html"));
  const auto meas = nlohmann::json::parse(testing::ReadFile(P("out_hm/measurements.json")));
  const auto val = nlohmann::json::parse(testing::ReadFile(P("out_hm/validation.json")));
  const double mm_per_px =
      nlohmann::json::parse(testing::ReadFile(P("out_hm/calibration.json")))["mm_per_px"];
  const auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t at = html.find(what); at != std::string::npos; at = html.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<div class=colhead>right eye: CG</div>"), 1u);
  EXPECT_EQ(count(", CG\" src=\"data:image/jpeg;base64,"), 2 * meas["images"].size());
  double largest_shift_px = 0;
  for (const auto& im : meas["images"])
    largest_shift_px = std::max(largest_shift_px, std::hypot(im["head_shift_px"][0].get<double>(),
                                                             im["head_shift_px"][1].get<double>()));
  EXPECT_GT(largest_shift_px * mm_per_px, 0.2) << "the head must move for this test";
  size_t checked = 0;
  for (const auto& im : meas["images"]) {
    const double gaze = im["gaze_deg"];
    for (const char* side : {"right", "left"}) {
      const std::string key =
          "data-photo=\"" + im["file"].get<std::string>() + "\" data-side=\"" + side + "\">";
      const size_t at = html.find(key);
      ASSERT_NE(at, std::string::npos) << key;
      const size_t cap = html.find("<figcaption>", at), end = html.find("</figcaption>", at);
      ASSERT_LT(cap, end) << key;
      const std::string caption = html.substr(cap, end - cap);
      for (const char* lid : {"upper", "lower"}) {
        const std::string label = std::string(lid) + " tip: predicted − measured ";
        const size_t l = caption.find(label);
        ASSERT_NE(l, std::string::npos) << key << caption;
        const double shown = std::stod(caption.substr(l + label.size()));
        double want = 0;  // at 0°: the 0° tip itself
        bool known = gaze == 0;
        for (const auto& c : val["comparisons"]) {
          if (c["gaze_deg"] == gaze && c["muscle"] == std::string(side) + "_" + lid) {
            want = c["error_mm"][1];
            known = true;
          }
        }
        if (!known) continue;  // a fitted angle: its residual is not per photo
        // Pixels to mm at the board centre's scale: within 0.002 mm and 3 %.
        EXPECT_NEAR(shown, want, 0.002 + 0.03 * std::abs(want))
            << im["file"] << " " << side << " " << lid;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 4u * 3u);  // 0°, +7.5° and -7.5°, four lids each
  // validation.json's predicted tip is in the validation photo's pixels (its
  // head shift included): it lies from the measured tip by the dy error.
  for (const auto& c : val["comparisons"]) {
    ASSERT_TRUE(c.contains("predicted_tip_px") && c.contains("measured_tip_px")) << c;
    const double up_mm =
        -(c["predicted_tip_px"][1].get<double>() - c["measured_tip_px"][1].get<double>()) *
        mm_per_px;
    const double want = c["error_mm"][1];
    EXPECT_NEAR(up_mm, want, 0.01 + 0.03 * std::abs(want)) << c["muscle"] << " " << c["gaze_deg"];
  }
  // One displacement plot per lid, its prediction and its two validation points.
  EXPECT_EQ(count("<polyline class=\"prediction\""), 4u);
  EXPECT_EQ(count("<rect class=\"validation\""), 8u);
}

TEST_F(RunCli, ABrokenSessionStopsAtTheFailingStage) {
  // The board photo replaced by a gaze photo: calib finds no board.
  std::filesystem::create_directories(*dir_ / "broken");
  for (const auto& e : std::filesystem::directory_iterator(*dir_ / "s"))
    std::filesystem::copy_file(e.path(), *dir_ / "broken" / e.path().filename());
  std::filesystem::copy_file(*dir_ / "s" / "gaze_000.jpg", *dir_ / "broken" / "board.jpg",
                             std::filesystem::copy_options::overwrite_existing);
  const RunResult r = RunBinary(testing::Env("LIDCAL_BIN"), {"run", P("broken"), "-o", P("out_b")});
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("board.jpg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stopped at calib"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "out_b" / "calibration.json"));
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "out_b" / "measurements.json"));

  // Measure fails after calib succeeded: calibration.json stays.
  std::filesystem::create_directories(*dir_ / "broken2");
  for (const auto& e : std::filesystem::directory_iterator(*dir_ / "s"))
    std::filesystem::copy_file(e.path(), *dir_ / "broken2" / e.path().filename());
  {
    // A manifest whose ROIs point at bare skin: no eye, nothing measurable.
    auto m = nlohmann::json::parse(testing::ReadFile(P("broken2/session.json")));
    m["eyes"]["right"]["roi"] = {0, 0, 60, 40};
    m["eyes"]["left"]["roi"] = {1000, 0, 60, 40};  // the photo is 1120 px wide
    m.erase("rig_definition");
    std::ofstream(P("broken2/session.json")) << m.dump(2);
  }
  const RunResult r2 =
      RunBinary(testing::Env("LIDCAL_BIN"), {"run", P("broken2"), "-o", P("out_c")});
  EXPECT_EQ(r2.exit_code, 5) << r2.err;
  EXPECT_NE(r2.err.find("stopped at measure"), std::string::npos) << r2.err;
  EXPECT_TRUE(std::filesystem::exists(*dir_ / "out_c" / "calibration.json"));
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "out_c" / "measurements.json"));
}

TEST_F(RunCli, BatchRunsEverySessionAndReportsEach) {
  // A folder of sessions: the good one twice (copied) and a broken one.
  const auto copy_session = [&](const std::string& name) {
    std::filesystem::create_directories(*dir_ / "batch" / name);
    for (const auto& e : std::filesystem::directory_iterator(*dir_ / "s"))
      std::filesystem::copy_file(e.path(), *dir_ / "batch" / name / e.path().filename());
  };
  copy_session("a");
  copy_session("b");
  copy_session("c_broken");
  std::filesystem::copy_file(*dir_ / "s" / "gaze_000.jpg",
                             *dir_ / "batch" / "c_broken" / "board.jpg",
                             std::filesystem::copy_options::overwrite_existing);
  // Their manifests name ../rig/rig_def.json; a folder without session.json is
  // not taken for a session.
  std::filesystem::copy(*dir_ / "rig", *dir_ / "batch" / "rig");
  const RunResult r =
      RunBinary(testing::Env("LIDCAL_BIN"), {"run", P("batch"), "-o", P("batch_out"), "-j", "2"});
  EXPECT_EQ(r.exit_code, 5) << r.err;  // the broken session's code
  for (const char* name : {"a", "b"}) {
    EXPECT_TRUE(std::filesystem::exists(*dir_ / "batch_out" / name / "report.html")) << name;
    EXPECT_NE(r.out.find(std::string("| ") + name + " | ok |"), std::string::npos) << r.out;
  }
  EXPECT_NE(r.out.find("| c_broken | failed (exit 5) |"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(*dir_ / "batch_out" / "c_broken" / "run.log"));
  EXPECT_NE(r.err.find("c_broken: FAILED: lidcal run: stopped at calib:"), std::string::npos)
      << r.err;
}

// Killing `lidcal run` (SIGKILL, no chance to clean up) at several moments
// leaves each output either complete or absent: every JSON present parses,
// every PNG present decodes (lidcal check --image), report.html is whole.
TEST_F(RunCli, KilledAtAnyMomentLeavesCompleteFilesOrNone) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  for (int delay_ms : {30, 120, 300, 600, 1000, 1600}) {
    const std::string out = P("killed_" + std::to_string(delay_ms));
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int devnull = open("/dev/null", O_WRONLY);
      dup2(devnull, 1);
      dup2(devnull, 2);
      execl(bin.c_str(), bin.c_str(), "run", P("s").c_str(), "-o", out.c_str(), nullptr);
      _exit(127);
    }
    usleep(static_cast<useconds_t>(delay_ms) * 1000);
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!std::filesystem::exists(out)) continue;
    for (const auto& e : std::filesystem::recursive_directory_iterator(out)) {
      if (!e.is_regular_file()) continue;
      const std::string name = e.path().filename().string();
      if (name.find(".tmp-") != std::string::npos) continue;  // a temporary, never a result name
      const std::string ext = e.path().extension().string();
      if (ext == ".json") {
        EXPECT_TRUE(nlohmann::json::accept(testing::ReadFile(e.path()))) << e.path();
      } else if (ext == ".png") {
        EXPECT_EQ(RunBinary(bin, {"check", "--image", e.path().string()}).exit_code, 0) << e.path();
      } else if (ext == ".html") {
        const std::string html = testing::ReadFile(e.path());
        EXPECT_NE(html.find("</html>"), std::string::npos) << e.path();
      }
    }
  }
}

// The same inputs give byte-identical JSON whatever the number of threads
// OpenCV may use (its parallel loops, the two eyes measured at once).
TEST_F(RunCli, OutputsDoNotDependOnThreads) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  setenv("OPENCV_FOR_THREADS_NUM", "1", 1);
  RunResult r = RunBinary(bin, {"run", P("s"), "-o", P("t1")});
  unsetenv("OPENCV_FOR_THREADS_NUM");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunBinary(bin, {"run", P("s"), "-o", P("t2")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"calibration.json", "measurements.json", "rig.json", "validation.json",
                        "report.html", "export/driver_curves.json", "export/rig_morphs.glb"})
    EXPECT_EQ(testing::ReadFile(*dir_ / "t1" / f), testing::ReadFile(*dir_ / "t2" / f)) << f;
}

}  // namespace
}  // namespace lidcal
