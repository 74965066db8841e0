// The bad-input suite (hardening issue): every subcommand through the real
// binary, one case per row. Each bad input must give a documented non-zero
// exit code, one stderr line naming the file (and the field where there is
// one), and no output file; a few good-but-unusual inputs (16-bit, grey, RGBA,
// EXIF-rotated photos, unknown fields, an eye closed in one photo) must work.
// The test prints the table (case | exit | message) for the notes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

std::string Encode(const cv::Mat& m, const std::string& ext) {
  std::vector<unsigned char> b;
  cv::imencode(ext, m, b);
  return std::string(b.begin(), b.end());
}

TEST(BadInputs, EverySubcommandAnswersWithOneLineAndWritesNothing) {
  testing::TempDir dir;
  const auto P = [&](const std::string& n) { return (dir / n).string(); };
  const std::string bin = testing::Env("LIDCAL_BIN");
  const std::string render = testing::Env("LIDCAL_RENDER_BIN");
  ASSERT_EQ(RunBinary(render, {"--sample-rig", "-o", P("rig")}).exit_code, 0);
  ASSERT_EQ(RunBinary(render, {"-o", P("s"), "--px-per-mm", "8", "--seed", "9", "--supersamples",
                               "13", "--rig-definition", "../rig/rig_def.json"})
                .exit_code,
            0);
  ASSERT_EQ(RunBinary(bin, {"calib", P("s/session.json"), "-o", P("cal.json")}).exit_code, 0);
  ASSERT_EQ(RunBinary(bin, {"measure", P("s/session.json"), "--calibration", P("cal.json"), "-o",
                            P("meas.json")})
                .exit_code,
            0);
  ASSERT_EQ(RunBinary(bin, {"fit", P("meas.json"), "--rig-def", P("rig/rig_def.json"), "-o",
                            P("rig.json")})
                .exit_code,
            0);
  const auto manifest = nlohmann::json::parse(testing::ReadFile(P("s/session.json")));
  const std::string jpeg = testing::ReadFile(P("s/gaze_000.jpg"));
  const auto write_manifest = [&](const std::string& name, const nlohmann::json& m) {
    testing::WriteFile(dir / "s" / name, m.dump(1));
    return (dir / "s" / name).string();
  };
  // Files.
  testing::WriteFile(dir / "zero.jpg", "");
  testing::WriteFile(dir / "truncated.jpg", jpeg.substr(0, jpeg.size() / 2));
  std::string corrupt_png = Encode(cv::Mat(40, 60, CV_8UC1, cv::Scalar(90)), ".png");
  for (size_t i = 40; i < corrupt_png.size(); i += 7)
    corrupt_png[i] = static_cast<char>(corrupt_png[i] ^ 0x5a);
  testing::WriteFile(dir / "corrupt.png", corrupt_png);
  testing::WriteFile(dir / "text.jpg", "this is not a photo\n");
  std::string huge = Encode(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), ".png");
  for (int k = 0; k < 2; ++k) {  // IHDR width and height: 100000
    const size_t at = 16 + 4 * static_cast<size_t>(k);
    huge[at] = 0;
    huge[at + 1] = 0x01;
    huge[at + 2] = static_cast<char>(0x86);
    huge[at + 3] = static_cast<char>(0xA0);
  }
  testing::WriteFile(dir / "huge.png", huge);
  cv::Mat deep(30, 40, CV_16UC1, cv::Scalar(40000));
  testing::WriteFile(dir / "deep16.png", Encode(deep, ".png"));
  testing::WriteFile(dir / "rgba.png",
                     Encode(cv::Mat(30, 40, CV_8UC4, cv::Scalar(1, 2, 3, 4)), ".png"));
  testing::WriteFile(dir / "grey.pgm", Encode(cv::Mat(30, 40, CV_8UC1, cv::Scalar(7)), ".pgm"));
  const std::string small = Encode(cv::Mat(30, 40, CV_8UC3, cv::Scalar(9, 99, 199)), ".jpg");
  testing::WriteFile(dir / "rotated.jpg",
                     small.substr(0, 2) + testing::ExifApp1(6) + small.substr(2));
  std::filesystem::create_directories(dir / "a dir.jpg");
  // Manifests.
  nlohmann::json m = manifest;
  m["images"][0]["gaze_deg"] = 5;
  const std::string no0 = write_manifest("no0.json", m);
  m = manifest;
  m["images"][1]["gaze_deg"] = 0;
  const std::string two0 = write_manifest("two0.json", m);
  m = manifest;
  m["images"][2]["gaze_deg"] = 15;
  const std::string dup = write_manifest("dup.json", m);
  m = manifest;
  m["images"][1]["gaze_deg"] = "up";
  const std::string nonnum = write_manifest("nonnum.json", m);
  m = manifest;
  m["format"] = "lidcal.session/9";
  const std::string fmt = write_manifest("format9.json", m);
  m = manifest;
  m["images"][0]["colour"] = "blue";
  const std::string unknown = write_manifest("unknown.json", m);
  m = manifest;
  m["images"][1]["rol"] = "validation";  // a typo that would make it a fit photo
  const std::string typo = write_manifest("typo.json", m);
  m = manifest;
  m["eyes"]["right"]["roi"] = {-5, 0, 50, 50};
  const std::string roi = write_manifest("roi.json", m);
  m = manifest;
  m["board"]["inner_corners"] = {10, 6};
  const std::string wrongboard = write_manifest("wrongboard.json", m);
  testing::WriteFile(dir / "s" / "malformed.json", "{\"format\": \"lidcal.session/1\", images: [}");
  // Half the board photo: the board cut in two.
  cv::Mat board = cv::imread(P("s/board.jpg"));
  cv::imwrite(P("s/half_board.jpg"), board(cv::Rect(0, 0, board.cols / 2, board.rows)).clone());
  cv::Mat half_canvas(board.size(), board.type(), cv::Scalar(90, 110, 150));
  board(cv::Rect(0, 0, board.cols / 2, board.rows))
      .copyTo(half_canvas(cv::Rect(0, 0, board.cols / 2, board.rows)));
  cv::imwrite(P("s/board_half_visible.jpg"), half_canvas);
  m = manifest;
  m["board"]["image"] = "board_half_visible.jpg";
  const std::string halfboard = write_manifest("halfboard.json", m);
  // Calibration files.
  testing::WriteFile(dir / "cal_bad.json",
                     R"({"format": "lidcal.calibration/1", "mm_per_px": -1})");
  auto cal = nlohmann::json::parse(testing::ReadFile(P("cal.json")));
  cal["camera"] = {{"image_size", {640, 480}},
                   {"K", {{500, 0, 320}, {0, 500, 240}, {0, 0, 1}}},
                   {"dist", {0, 0, 0, 0, 0}}};
  testing::WriteFile(dir / "cal_size.json", cal.dump());
  // Rig definitions and meshes.
  const std::string def = testing::ReadFile(P("rig/rig_def.json"));
  const auto bad_def = [&](const std::string& name, const std::string& from,
                           const std::string& to) {
    std::string s = def;
    const auto pos = s.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos != std::string::npos) s.replace(pos, from.size(), to);
    testing::WriteFile(dir / "rig" / name, s);
    return (dir / "rig" / name).string();
  };
  const std::string nan_def = bad_def("nan_def.json", "9.0", "1e999");
  const std::string neg_def = bad_def("neg_def.json", "\"inner_radii\": [\n        9.0",
                                      "\"inner_radii\": [\n        -9.0");
  const std::string model_def = bad_def("model_def.json", "\"eye_muscle\"", "\"spline\"");
  testing::WriteFile(dir / "bad.obj", "v 0 0 0\nv 1 x 0\n");
  testing::WriteFile(dir / "meas_none.json",
                     R"({"format": "lidcal.measurements/1", "displacements": []})");
  std::filesystem::create_directories(dir / "empty_dir");
  testing::WriteFile(dir / "board9.json",
                     R"({"type": "checkerboard", "inner_corners": [9, 6], "square_mm": 4})");
  testing::WriteFile(dir / "board_bad.json",
                     R"({"type": "checkerboard", "inner_corners": [9, 6], "square_mm": "4"})");
  m = manifest;
  m["images"][1]["file"] = "../truncated.jpg";
  const std::string trunc = write_manifest("trunc.json", m);

  struct Case {
    std::string name;
    std::vector<std::string> args;
    int code;
    std::vector<std::string> needles;
    std::string output;  // must not exist afterwards ("" = none expected)
  };
  const std::string x = P("x.json");
  const std::vector<Case> cases = {
      {"zero-byte photo", {"check", "--image", P("zero.jpg")}, 3, {"zero.jpg", "empty"}, ""},
      {"truncated JPEG",
       {"check", "--image", P("truncated.jpg")},
       3,
       {"truncated.jpg", "truncated"},
       ""},
      {"corrupt PNG", {"check", "--image", P("corrupt.png")}, 3, {"corrupt.png"}, ""},
      {"text file named .jpg",
       {"check", "--image", P("text.jpg")},
       3,
       {"text.jpg", "not an image"},
       ""},
      {"PNG header claiming 100000x100000",
       {"check", "--image", P("huge.png")},
       3,
       {"huge.png", "100000x100000"},
       ""},
      {"missing photo, space + non-UTF-8 name",
       {"check", "--image", P("sp ace \xff.jpg")},
       3,
       {"sp ace", "file not found"},
       ""},
      {"directory where a photo is expected",
       {"check", "--image", P("a dir.jpg")},
       3,
       {"a dir.jpg", "is a directory"},
       ""},
      {"16-bit PNG (accepted)", {"check", "--image", P("deep16.png")}, 0, {}, ""},
      {"RGBA PNG (accepted)", {"check", "--image", P("rgba.png")}, 0, {}, ""},
      {"grey PGM (accepted)", {"check", "--image", P("grey.pgm")}, 0, {}, ""},
      {"EXIF-rotated JPEG (accepted, turned upright)",
       {"check", "--image", P("rotated.jpg")},
       0,
       {},
       ""},
      {"manifest missing", {"check", P("s/nope.json")}, 3, {"nope.json", "file not found"}, ""},
      {"manifest malformed",
       {"check", P("s/malformed.json")},
       3,
       {"malformed.json", "malformed JSON"},
       ""},
      {"no 0° image", {"check", no0}, 3, {"no0.json", "gaze_deg 0"}, ""},
      {"two 0° images", {"check", two0}, 3, {"two0.json", "images[1].gaze_deg"}, ""},
      {"duplicate angle", {"check", dup}, 3, {"dup.json", "images[2].gaze_deg"}, ""},
      {"non-numeric angle",
       {"check", nonnum},
       3,
       {"nonnum.json", "images[1].gaze_deg", "expected a number, got a string \"up\""},
       ""},
      {"mistyped field (within edit distance 2 of a known one)",
       {"check", typo},
       3,
       {"typo.json: images[1].rol: unknown field; did you mean role?"},
       ""},
      {"a photo given as the manifest",
       {"check", P("s/gaze_000.jpg")},
       3,
       {"gaze_000.jpg: is a JPEG image, not a session manifest: give the session folder or its "
        "session.json"},
       ""},
      {"unknown format", {"check", fmt}, 3, {"format9.json", "format"}, ""},
      {"unknown field (warning, accepted)",
       {"check", unknown},
       0,
       {"warning:", "images[0].colour"},
       ""},
      {"ROI out of the photo", {"check", roi}, 3, {"roi.json", "eyes.right.roi"}, ""},
      {"calib: board absent",
       {"calib", "--board", P("board9.json"), P("s/gaze_000.jpg"), "-o", x},
       5,
       {"gaze_000.jpg", "no 9x6 checkerboard"},
       x},
      {"calib: board spec field of the wrong type",
       {"calib", "--board", P("board_bad.json"), P("s/board.jpg"), "-o", x},
       3,
       {"board_bad.json", "square_mm"},
       x},
      {"calib: board of the wrong size",
       {"calib", wrongboard, "-o", x},
       5,
       {"board.jpg", "no 10x6 checkerboard", "9x6"},
       x},
      {"calib: board half visible",
       {"calib", halfboard, "-o", x},
       5,
       {"board_half_visible.jpg", "checkerboard"},
       x},
      {"calib: output folder missing",
       {"calib", P("s/session.json"), "-o", P("no/such/x.json")},
       4,
       {"no/such", "does not exist"},
       ""},
      {"calib: output on a read-only file system",
       {"calib", P("s/session.json"), "-o", "/proc/lidcal_x.json"},
       4,
       {"/proc"},
       ""},
      {"calib: --threads 0",
       {"calib", P("s/session.json"), "-o", x, "--threads", "0"},
       3,
       {"threads"},
       x},
      {"measure: calibration missing",
       {"measure", P("s/session.json"), "--calibration", P("nope.json"), "-o", x},
       3,
       {"nope.json", "file not found"},
       x},
      {"measure: calibration out of range",
       {"measure", P("s/session.json"), "--calibration", P("cal_bad.json"), "-o", x},
       3,
       {"cal_bad.json"},
       x},
      {"measure: camera of another size",
       {"measure", P("s/session.json"), "--calibration", P("cal_size.json"), "-o", x},
       3,
       {"cal_size.json", "camera.image_size"},
       x},
      {"measure: photo with no eye",
       {"measure", "--image", P("grey.pgm"), "-o", x},
       5,
       {"grey.pgm", "no lid tip measurable"},
       x},
      {"measure: truncated gaze photo in the session",
       {"measure", trunc, "-o", x},
       3,
       {"truncated.jpg", "truncated"},
       x},
      {"fit: rig definition with a huge number (1e999)",
       {"fit", P("meas.json"), "--rig-def", nan_def, "-o", x},
       3,
       {"nan_def.json"},
       x},
      {"fit: negative radius",
       {"fit", P("meas.json"), "--rig-def", neg_def, "-o", x},
       3,
       {"neg_def.json", "inner_radii[0]"},
       x},
      {"fit: unknown muscle model",
       {"fit", P("meas.json"), "--rig-def", model_def, "-o", x},
       3,
       {"model_def.json", "model", "spline"},
       x},
      {"fit: measurements of the wrong format",
       {"fit", P("cal.json"), "--rig-def", P("rig/rig_def.json"), "-o", x},
       3,
       {"cal.json", "format"},
       x},
      {"fit: no displacement",
       {"fit", P("meas_none.json"), "--rig-def", P("rig/rig_def.json"), "-o", x},
       5,
       {"meas_none.json"},
       x},
      {"deform: mesh missing",
       {"deform", P("rig.json"), P("nope.obj"), "--gaze-deg", "5", "-o", P("x.obj")},
       3,
       {"nope.obj", "file not found"},
       P("x.obj")},
      {"deform: malformed vertex",
       {"deform", P("rig.json"), P("bad.obj"), "--gaze-deg", "5", "-o", P("x.obj")},
       3,
       {"bad.obj", "line 2"},
       P("x.obj")},
      {"deform: gaze not a number",
       {"deform", P("rig.json"), P("rig/face.obj"), "--gaze-deg", "up", "-o", P("x.obj")},
       2,
       {"gaze-deg"},
       P("x.obj")},
      {"validate: rig of the wrong format",
       {"validate", P("meas.json"), P("meas.json"), "-o", x},
       3,
       {"meas.json", "format"},
       x},
      {"validate: no validation displacement",
       {"validate", P("rig.json"), P("meas_none.json"), "-o", x},
       5,
       {"meas_none.json", "validation"},
       x},
      {"init: not a folder", {"init", P("zero.jpg")}, 3, {"zero.jpg", "not a folder"}, ""},
      {"init: folder without photos",
       {"init", P("empty_dir")},
       3,
       {"empty_dir", "no photos"},
       P("empty_dir/session.json")},
      {"export: malformed mesh",
       {"export", P("rig.json"), P("bad.obj"), "-o", P("ex")},
       3,
       {"bad.obj", "line 2"},
       P("ex/driver_curves.json")},
      {"run: session folder missing",
       {"run", P("nowhere"), "-o", P("run_x")},
       3,
       {"nowhere: no such file or folder"},
       P("run_x/calibration.json")},
      {"run: a photo given as the session",
       {"run", P("s/gaze_000.jpg"), "-o", P("run_j")},
       3,
       {"gaze_000.jpg: is a JPEG image, not a session manifest"},
       P("run_j/calibration.json")},
      {"measure --image with --calibration (a bad command line)",
       {"measure", "--image", P("s/gaze_000.jpg"), "--calibration", P("cal.json"), "-o",
        P("mi.json")},
       2,
       {"--calibration is for a session"},
       P("mi.json")},
      {"run: board half visible",
       {"run", halfboard, "-o", P("run_h")},
       5,
       {"board_half_visible.jpg", "stopped at calib"},
       P("run_h/calibration.json")},
      {"unknown subcommand", {"frobnicate"}, 2, {"unknown subcommand 'frobnicate'"}, ""},
  };

  std::printf("| case | exit | message |\n|---|---|---|\n");
  int n = 0;
  for (const Case& c : cases) {
    const RunResult r = RunBinary(bin, c.args);
    ++n;
    const auto lines = r.ErrLines();
    std::string first = lines.empty() ? "" : lines[0];
    const std::string dir_prefix = dir.path().string() + "/";
    for (size_t p = first.find(dir_prefix); p != std::string::npos; p = first.find(dir_prefix)) {
      first.erase(p, dir_prefix.size());
    }
    if (first.size() > 150) first = first.substr(0, 147) + "...";
    std::printf("| %s | %d | `%s` |\n", c.name.c_str(), r.exit_code, first.c_str());
    EXPECT_EQ(r.exit_code, c.code) << c.name << ": " << r.err;
    if (c.code == 3 || c.code == 4 || c.code == 5) {
      EXPECT_EQ(lines.size(), 1u) << c.name << ": " << r.err;
    }
    for (const std::string& needle : c.needles) {
      EXPECT_NE(r.err.find(needle), std::string::npos) << c.name << ": " << r.err;
    }
    if (!c.output.empty()) {
      EXPECT_FALSE(std::filesystem::exists(c.output)) << c.name;
    }
  }
  EXPECT_GE(n, 40);

  // A warning is printed once per run, though calib and measure both read the
  // manifest.
  const RunResult warned = RunBinary(bin, {"run", unknown, "-o", P("run_w")});
  EXPECT_EQ(warned.exit_code, 0) << warned.err;
  size_t times = 0;
  for (const std::string& l : warned.ErrLines())
    times += l.find("images[0].colour: unknown field") != std::string::npos;
  EXPECT_EQ(times, 1u) << warned.err;

  // An eye closed in one photo: measure still writes, that lid is null with a
  // reason, and a warning line names the photo.
  cv::Mat up = cv::imread(P("s/gaze_up15.jpg"));
  const auto& roi_r = manifest["eyes"]["right"]["roi"];
  const cv::Rect r_eye(roi_r[0].get<int>(), roi_r[1].get<int>(), roi_r[2].get<int>(),
                       roi_r[3].get<int>());
  up(r_eye).setTo(up.at<cv::Vec3b>(5, 5));
  cv::imwrite(P("s/gaze_up15.jpg"), up);
  const RunResult closed = RunBinary(bin, {"measure", P("s/session.json"), "--calibration",
                                           P("cal.json"), "-o", P("closed.json")});
  EXPECT_EQ(closed.exit_code, 0) << closed.err;
  EXPECT_NE(closed.err.find("gaze_up15.jpg"), std::string::npos) << closed.err;
  const auto meas = nlohmann::json::parse(testing::ReadFile(P("closed.json")));
  const auto& eye = meas["images"][1]["eyes"]["right"];
  EXPECT_TRUE(eye["upper"]["tip_px"].is_null());
  EXPECT_TRUE(eye["upper"].contains("reason"));
  EXPECT_TRUE(meas["displacements"][0]["right_upper_mm"].is_null());
  std::printf("| eye closed in one photo (measured, null + reason) | %d | `%s` |\n",
              closed.exit_code,
              closed.ErrLines().empty() ? "" : closed.ErrLines()[0].substr(0, 140).c_str());
}

}  // namespace
}  // namespace lidcal
