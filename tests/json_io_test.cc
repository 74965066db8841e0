#include "lidcal/core/json_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lidcal/core/error.h"
#include "test_util.h"

namespace lidcal {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(JsonView, NamesFileAndFieldPath) {
  const Json doc = ParseJson(
      R"({"images": [{"gaze_deg": 0}, {"gaze_deg": 15}, {"gaze_deg": "up"}]})", "session.json");
  const JsonView root(doc, "session.json");
  EXPECT_EQ(ErrorOf([&] { root.Get("images").At(2).Get("gaze_deg").Number(); }),
            "session.json: images[2].gaze_deg: expected a number, got a string \"up\"");
  EXPECT_EQ(ErrorOf([&] { root.Get("images").At(1).Get("file"); }),
            "session.json: images[1].file: missing field");
  EXPECT_EQ(ErrorOf([&] { root.Get("board"); }), "session.json: board: missing field");
  EXPECT_EQ(root.Get("images").At(1).Get("gaze_deg").Number(), 15);
}

TEST(JsonView, RangesAndIntegers) {
  EXPECT_EQ(ErrorOf([] { ParseJson(R"({"c": 1e400})", "x.json"); }),
            "x.json: malformed JSON: number overflow parsing '1e400'");
  const Json doc = ParseJson(R"({"a": 1.5, "b": -3, "d": [1, 2]})", "x.json");
  const JsonView root(doc, "x.json");
  EXPECT_EQ(ErrorOf([&] { root.Get("a").Int(); }), "x.json: a: expected a whole number, got 1.5");
  EXPECT_EQ(ErrorOf([&] { root.Get("b").PositiveNumber(); }),
            "x.json: b: expected a positive number, got -3");
  EXPECT_EQ(ErrorOf([&] { root.Get("d").Numbers(3); }),
            "x.json: d: expected an array of 3 numbers, got 2 elements");
  EXPECT_EQ(ErrorOf([&] { root.Get("b").IntInRange(0, 10); }),
            "x.json: b: value -3 is out of range [0, 10]");
}

TEST(JsonView, UnknownMembers) {
  const Json doc = ParseJson(R"({"format": "x/1", "gaze": 1, "eyes": {"rigth": {}}})", "s.json");
  const JsonView root(doc, "s.json");
  EXPECT_EQ(root.UnknownMembers({"format", "eyes"}), std::vector<std::string>{"gaze"});
  EXPECT_EQ(root.Get("eyes").UnknownMembers({"right", "left"}),
            std::vector<std::string>{"eyes.rigth"});
}

TEST(ReadJsonDocument, ChecksFormat) {
  testing::TempDir dir;
  const auto path = dir / "c.json";
  testing::WriteFile(path, R"({"format": "lidcal.session/2"})");
  EXPECT_NE(ErrorOf([&] {
              ReadJsonDocument(path, "lidcal.session", 1);
            }).find("format: version \"lidcal.session/2\" is not supported"),
            std::string::npos);
  testing::WriteFile(path, R"({"format": "lidcal.rig/1"})");
  EXPECT_NE(ErrorOf([&] {
              ReadJsonDocument(path, "lidcal.session", 1);
            }).find("format: expected \"lidcal.session/1\", got \"lidcal.rig/1\""),
            std::string::npos);
  testing::WriteFile(path, R"({"subject": "a"})");
  EXPECT_EQ(ErrorOf([&] { ReadJsonDocument(path, "lidcal.session", 1); }),
            path.string() + ": format: missing field");
  testing::WriteFile(path, "[1, 2]");
  EXPECT_EQ(ErrorOf([&] { ReadJsonDocument(path, "lidcal.session", 1); }),
            path.string() + ": expected a JSON object, got an array");
  testing::WriteFile(path, "{\"format\": \n\"lidcal.session/1\",, }");
  const std::string e = ErrorOf([&] { ReadJsonDocument(path, "lidcal.session", 1); });
  EXPECT_EQ(e.find(path.string() + ": malformed JSON: parse error at line 2"), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(DumpJson, DeterministicAndRejectsNonFinite) {
  OrderedJson j;
  j["format"] = "lidcal.x/1";
  j["b"] = 0.1;
  j["a"] = {1.0 / 3.0, 2};
  const std::string text = DumpJson(j);
  EXPECT_EQ(text, DumpJson(j));
  EXPECT_LT(text.find("format"), text.find("\"b\""));  // insertion order kept
  EXPECT_NE(text.find("0.1,"), std::string::npos);
  EXPECT_EQ(text.back(), '\n');
  // Shortest round-trip text: reads back to the same double.
  EXPECT_EQ(Json::parse(text)["a"][0].get<double>(), 1.0 / 3.0);
  j["bad"] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(DumpJson(j), std::logic_error);
}

TEST(RoundTo, PrintsAsShortAsTheDecimal) {
  // 353287 × 0.001 is 353.28700000000003; the rounded value must print as 353.287.
  OrderedJson j = {RoundTo(353.28712, 1e-3), RoundTo(-0.00049, 1e-3), RoundTo(0.123456, 1e-4),
                   RoundTo(17.3, 0.5), RoundTo(1234, 10)};
  EXPECT_EQ(j.dump(), "[353.287,0.0,0.1235,17.5,1230.0]");
}

}  // namespace
}  // namespace lidcal
