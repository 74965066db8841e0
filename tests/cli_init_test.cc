// `lidcal init` through the real binary: a folder of photos named as the
// sample sessions are gets a manifest that `check` accepts once the board is
// given; what the names do not give is a FILL IN placeholder that `check`
// reports by field; an existing manifest is not replaced without --force.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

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
  testing::WriteFile(dir / "board.json",
                     R"({"type": "checkerboard", "inner_corners": [9, 6], "square_mm": 4})");

  const std::string bin = testing::Env("LIDCAL_BIN");
  r = RunBinary(bin, {"init", photos.string(), "--board", (dir / "board.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(testing::ReadFile(photos / "session.json"));
  EXPECT_EQ(m["board"]["image"], "board.jpg");
  EXPECT_EQ(m["board"]["square_mm"], 4.0);
  ASSERT_EQ(m["images"].size(), 5u);
  EXPECT_EQ(m["images"][0]["gaze_deg"], 0.0);
  EXPECT_EQ(m["images"][0]["file"], "gaze_000.jpg");
  for (const auto& im : m["images"]) {
    const double g = im["gaze_deg"].get<double>();
    if (g == 15.0) {
      EXPECT_EQ(im["file"].size(), 2u);  // two photos at +15
    }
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
  r = RunBinary(bin, {"init", photos.string(), "--force"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("IMG_0042.jpg"), std::string::npos) << r.err;
  r = RunBinary(bin, {"check", (photos / "session.json").string()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("board.type"), std::string::npos) << r.err;

  r = RunBinary(bin, {"init", (dir / "nope").string()});
  EXPECT_EQ(r.exit_code, 3);
}

}  // namespace
}  // namespace lidcal
