// `lidcal init` through the real binary: a folder of photos named as the
// sample sessions are gets a manifest that `check` accepts once the board is
// given; what the names do not give is a FILL IN placeholder that `check`
// reports by field; an existing manifest is not replaced without --force.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <map>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

TEST(InitCli, ManifestFromFileNames) {
  testing::TempDir dir;
  RunResult r = RunBinary(
      testing::Env("LIDCAL_RENDER_BIN"),
      {"-o", (dir / "s").string(), "--px-per-mm", "6", "--seed", "3", "--supersamples", "13"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto photos = dir / "photos";
  std::filesystem::create_directories(photos);
  for (const auto& e : std::filesystem::directory_iterator(dir / "s"))
    if (e.path().extension() == ".jpg")
      std::filesystem::copy_file(e.path(), photos / e.path().filename());
  std::filesystem::copy_file(dir / "s" / "gaze_up15.jpg", photos / "Up_15_second.jpg");
  // A decimal point written as a point: -7.5°, not -7°.
  std::filesystem::copy_file(dir / "s" / "gaze_dn07p5.jpg", photos / "gaze_dn07.5_again.jpg");
  testing::WriteFile(dir / "board.json",
                     R"({"type": "checkerboard", "inner_corners": [9, 6], "square_mm": 4})");

  const std::string bin = testing::Env("LIDCAL_BIN");
  r = RunBinary(bin, {"init", photos.string(), "--board", (dir / "board.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(testing::ReadFile(photos / "session.json"));
  EXPECT_EQ(m["subject"], "photos");
  EXPECT_EQ(m["board"]["image"], "board.jpg");
  EXPECT_EQ(m["board"]["square_mm"], 4.0);
  ASSERT_EQ(m["images"].size(), 5u);
  EXPECT_EQ(m["images"][0]["gaze_deg"], 0.0);
  EXPECT_EQ(m["images"][0]["file"], "gaze_000.jpg");
  for (const auto& im : m["images"]) {
    const double g = im["gaze_deg"].get<double>();
    if (g == 15.0 || g == -7.5) {
      EXPECT_EQ(im["file"].size(), 2u) << g;  // two photos at +15 and at -7.5
    }
    EXPECT_NE(g, -7.0);
    if (std::abs(g) == 7.5) {
      EXPECT_EQ(im["role"], "validation");
    }
    if (std::abs(g) == 15) {
      EXPECT_FALSE(im.contains("role"));
    }
  }
  r = RunBinary(bin, {"check", (photos / "session.json").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;

  // Again: refused without --force; with --force and no board, placeholders.
  r = RunBinary(bin, {"init", photos.string()});
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  std::filesystem::copy_file(dir / "s" / "gaze_000.jpg", photos / "IMG_0042.jpg");
  r = RunBinary(bin, {"init", (photos / ".").string(), "--force"});  // "DIR/." names it too
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("IMG_0042.jpg"), std::string::npos) << r.err;
  // The board photo's grid is detected; its size in mm is left to fill in.
  const auto forced = nlohmann::json::parse(testing::ReadFile(photos / "session.json"));
  EXPECT_EQ(forced["subject"], "photos");
  EXPECT_EQ(forced["board"]["type"], "checkerboard");
  EXPECT_EQ(forced["board"]["inner_corners"], nlohmann::json::array({9, 6}));
  r = RunBinary(bin, {"check", (photos / "session.json").string()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("board.square_mm"), std::string::npos) << r.err;

  r = RunBinary(bin, {"init", (dir / "nope").string()});
  EXPECT_EQ(r.exit_code, 3);
}

// Camera file names (IMG_0001.JPG ...) say nothing: the board photo is found
// by detecting its board (type and grid filled in), and the gaze photos are
// ordered by their pupils' height, the middle one 0°, each angle marked.
TEST(InitCli, CameraFileNamesFromThePhotos) {
  testing::TempDir dir;
  RunResult r = RunBinary(testing::Env("LIDCAL_RENDER_BIN"),
                          {"-o", (dir / "s").string(), "--px-per-mm", "8", "--seed", "4",
                           "--supersamples", "13", "--board", "apriltag"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto photos = dir / "camera";
  std::filesystem::create_directories(photos);
  const std::pair<const char*, const char*> names[] = {
      {"gaze_dn07p5.jpg", "IMG_0001.JPG"}, {"board.jpg", "IMG_0002.JPG"},
      {"gaze_up15.jpg", "IMG_0003.JPG"},   {"gaze_000.jpg", "IMG_0004.JPG"},
      {"gaze_dn15.jpg", "IMG_0005.JPG"},   {"gaze_up07p5.jpg", "IMG_0006.JPG"}};
  for (const auto& [from, to] : names) std::filesystem::copy_file(dir / "s" / from, photos / to);
  const std::string bin = testing::Env("LIDCAL_BIN");
  r = RunBinary(bin, {"init", photos.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("to check: gaze_deg of 5 photo(s)"), std::string::npos) << r.err;
  auto m = nlohmann::json::parse(testing::ReadFile(photos / "session.json"));
  EXPECT_EQ(m["board"]["image"], "IMG_0002.JPG");
  EXPECT_EQ(m["board"]["type"], "apriltag_grid");
  EXPECT_EQ(m["board"]["cols"], 6);
  EXPECT_EQ(m["board"]["rows"], 4);
  EXPECT_EQ(m["board"]["first_id"], 0);
  const std::map<std::string, double> expected = {{"IMG_0004.JPG", 0},
                                                  {"IMG_0003.JPG", 15},
                                                  {"IMG_0005.JPG", -15},
                                                  {"IMG_0006.JPG", 7.5},
                                                  {"IMG_0001.JPG", -7.5}};
  ASSERT_EQ(m["images"].size(), 5u);
  for (const auto& im : m["images"]) {
    EXPECT_EQ(im["gaze_deg"].get<double>(), expected.at(im["file"].get<std::string>()))
        << im["file"];
    EXPECT_NE(im["note"].get<std::string>().find("check"), std::string::npos);
  }
  // With the sizes filled in, the manifest is valid (the note is no warning).
  m["board"]["tag_mm"] = 5.0;
  m["board"]["gap_mm"] = 1.5;
  testing::WriteFile(photos / "session.json", m.dump(1));
  r = RunBinary(bin, {"check", (photos / "session.json").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lidcal
