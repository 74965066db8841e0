// `lidcal calib` through the real binary.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

class CalibCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const RunResult r =
        RunBinary(testing::Env("LIDCAL_RENDER_BIN"),
                  {"-o", (*dir_ / "s").string(), "--px-per-mm", "8", "--seed", "11"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // An AprilTag session (tag36h11 6x4) for the tests of tag grids.
    const RunResult t = RunBinary(testing::Env("LIDCAL_RENDER_BIN"),
                                  {"-o", (*dir_ / "tags").string(), "--board", "apriltag",
                                   "--px-per-mm", "8", "--seed", "4", "--supersamples", "13"});
    ASSERT_EQ(t.exit_code, 0) << t.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string P(const std::string& name) { return (*dir_ / name).string(); }
  static testing::TempDir* dir_;
};
testing::TempDir* CalibCli::dir_ = nullptr;

TEST_F(CalibCli, SessionCalibrationMatchesTruthAndIsDeterministic) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r =
      RunBinary(bin, {"calib", P("s/session.json"), "-o", P("cal1.json"), "--overlay", P("ov")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mm/px"), std::string::npos);
  const auto cal = nlohmann::json::parse(testing::ReadFile(P("cal1.json")));
  const auto truth = nlohmann::json::parse(testing::ReadFile(P("s/truth.json")));
  EXPECT_EQ(cal["format"], "lidcal.calibration/1");
  EXPECT_EQ(cal["images"][0]["file"], "board.jpg");
  EXPECT_EQ(cal["images"][0]["points_found"], 54);
  const double rel = cal["mm_per_px"].get<double>() / truth["board"]["mm_per_px"].get<double>() - 1;
  EXPECT_LT(std::abs(rel), 1e-3);
  EXPECT_TRUE(cal["provenance"]["inputs_sha256"].contains("board.jpg"));
  EXPECT_EQ(testing::ListFiles(P("ov")), std::vector<std::string>{"board_board.png"});
  r = RunBinary(bin, {"calib", P("s/session.json"), "-o", P("cal2.json")});
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(testing::ReadFile(P("cal1.json")), testing::ReadFile(P("cal2.json")));
}

// The AprilTag detector's thread count changes nothing in the output.
TEST_F(CalibCli, ByteIdenticalWhateverTheThreadCount) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r =
      RunBinary(bin, {"calib", P("tags/session.json"), "-o", P("t1.json"), "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunBinary(bin, {"calib", P("tags/session.json"), "-o", P("t2.json"), "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string a = testing::ReadFile(P("t1.json")), b = testing::ReadFile(P("t2.json"));
  // Only the echoed option differs.
  EXPECT_EQ(a.substr(0, a.find("\"provenance\"")), b.substr(0, b.find("\"provenance\"")));
}

// A board that does not match its declaration is an outcome (exit 5) that
// says what the photo shows; nothing is written. The right declaration passes.
TEST_F(CalibCli, BoardNotMatchingItsDeclarationIsRejected) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r;
  const auto board = [&](const std::string& name, int cols, int rows) {
    testing::WriteFile(*dir_ / name, R"({"type": "apriltag_grid", "family": "tag36h11", "cols": )" +
                                         std::to_string(cols) + R"(, "rows": )" +
                                         std::to_string(rows) +
                                         R"(, "tag_mm": 5, "gap_mm": 1.5, "first_id": 0})");
    return P(name);
  };
  const std::pair<std::string, std::string> wrong[] = {
      {board("b75.json", 7, 5), "tags 0-23 seen in 6 columns and 4 rows; declared cols 7, rows 5"},
      {board("b46.json", 4, 6), "tags 0-23 seen in 6 columns and 4 rows; declared cols 4, rows 6"},
      {board("b65.json", 6, 5),
       "board.rows: the board's paper ends 2.1 mm below row 4 (ids 18-23), where the declared row "
       "5 (ids 24-29) would be: tags 0-23 seen in 6 columns and 4 rows; declared cols 6, rows 5"}};
  for (const auto& [file, message] : wrong) {
    r = RunBinary(bin, {"calib", "--board", file, P("tags/board.jpg"), "-o", P("w.json")});
    EXPECT_EQ(r.exit_code, 5) << r.err;
    EXPECT_EQ(r.ErrLines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(P("w.json")));
  }
  r = RunBinary(
      bin, {"calib", "--board", board("b64.json", 6, 4), P("tags/board.jpg"), "-o", P("w.json")});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // A 9x6 checkerboard declared 8x5: the hint names the grid really visible.
  testing::WriteFile(*dir_ / "b85.json",
                     R"({"type": "checkerboard", "inner_corners": [8, 5], "square_mm": 4})");
  r = RunBinary(bin, {"calib", "--board", P("b85.json"), P("s/board.jpg"), "-o", P("w2.json")});
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("a 9x6 grid of inner corners is visible"), std::string::npos) << r.err;
}

TEST_F(CalibCli, BoardFileMode) {
  testing::WriteFile(*dir_ / "board.json",
                     R"({"type": "checkerboard", "inner_corners": [9, 6], "square_mm": 4})");
  const RunResult r =
      RunBinary(testing::Env("LIDCAL_BIN"),
                {"calib", "--board", P("board.json"), P("s/board.jpg"), "-o", P("cal3.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(testing::ReadFile(P("cal3.json")))["images"][0]["file"],
            P("s/board.jpg"));
}

TEST_F(CalibCli, FailuresWriteNothing) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  testing::WriteFile(*dir_ / "board9.json",
                     R"({"type": "checkerboard", "inner_corners": [9, 6], "square_mm": 4})");
  testing::WriteFile(*dir_ / "bad_board.json",
                     R"({"type": "checkerboard", "inner_corners": [9, 6], "square_mm": "4"})");
  struct Case {
    std::vector<std::string> args;
    int code;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      // The board is not in a gaze photo: an outcome, exit 5.
      {{"calib", "--board", P("board9.json"), P("s/gaze_000.jpg"), "-o", P("x.json"), "--overlay",
        P("ov_x")},
       5,
       {"gaze_000.jpg", "no 9x6 checkerboard"}},
      {{"calib", "--board", P("board9.json"), P("s/missing.jpg"), "-o", P("x.json")},
       3,
       {"missing.jpg", "file not found"}},
      {{"calib", "--board", P("bad_board.json"), P("s/board.jpg"), "-o", P("x.json")},
       3,
       {"bad_board.json: square_mm: expected a number, got a string"}},
      {{"calib", P("s/session.json"), "-o", P("no_such_dir/x.json")},
       4,
       {"no_such_dir", "does not exist"}},
      {{"calib", P("s/session.json"), "-o", P("x.json"), "--threads", "0"}, 3, {"threads"}},
      {{"calib", P("s/session.json")}, 2, {"--output"}},
      {{"calib", "--board", P("board9.json"), "-o", P("x.json")},
       2,
       {"--board BOARD.json with one or more photos"}},
  };
  for (const Case& c : cases) {
    const RunResult r = RunBinary(bin, c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args[1] << " " << r.err;
    const auto lines = r.ErrLines();
    ASSERT_GE(lines.size(), 1u);
    if (c.code != 2) {
      EXPECT_EQ(lines.size(), 1u) << r.err;
    }
    for (const std::string& n : c.needles) EXPECT_NE(r.err.find(n), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(P("x.json")));
  }
  EXPECT_TRUE(!std::filesystem::exists(P("ov_x")) || testing::ListFiles(P("ov_x")).empty());
}

}  // namespace
}  // namespace lidcal
