#include "lidcal/core/session.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string_view>
#include <vector>

#include "lidcal/core/error.h"

namespace lidcal {
namespace fs = std::filesystem;

namespace {

// Optimal string alignment distance (Levenshtein with adjacent swaps): "rol"
// is 1 from "role", "gaze_dge" 1 from "gaze_deg".
size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

// An unknown field within edit distance 2 of a known one is a typo that would
// silently change the session (a mistyped "role" makes a validation photo a
// fit photo): an error that names both. Other unknown fields (notes, a
// newer version's fields) are warnings. A key of one or two characters is too
// short to tell a typo from a different name.
void AddUnknown(const JsonView& v, std::initializer_list<std::string_view> known,
                std::vector<std::string>* warnings) {
  for (const std::string& path : v.UnknownMembers(known)) {
    const std::string_view key = std::string_view(path).substr(path.rfind('.') + 1);
    std::string_view nearest;
    size_t best = 3;
    for (std::string_view k : known) {
      const size_t d = EditDistance(key, k);
      if (d < best) {
        best = d;
        nearest = k;
      }
    }
    if (!nearest.empty() && key.size() > 2)
      throw InputError(v.file(), path, "unknown field; did you mean " + std::string(nearest) + "?");
    if (warnings) warnings->push_back(v.file() + ": " + path + ": unknown field (ignored)");
  }
}

std::string FormatDeg(double deg) {
  std::ostringstream s;
  s << deg;
  return s.str();
}

// Resolves a manifest-relative path and checks that it names a readable image.
// Returns the image's header; rethrows the image's problem under the manifest field.
ImageInfo CheckImageFile(const JsonView& field, const fs::path& path,
                         const ImageLoadOptions& options) {
  try {
    return ReadImageInfo(path, options);
  } catch (const InputError& e) {
    field.Fail(e.what());
  }
}

fs::path ResolvePath(const JsonView& field, const fs::path& base) {
  const std::string text = field.String();
  if (text.empty()) field.Fail("expected a file name, got an empty string");
  const fs::path p(text);
  return p.is_absolute() ? p : base / p;
}

RoiPx ParseRoi(const JsonView& v, int width, int height) {
  const std::vector<double> r = v.Numbers(4);
  const RoiPx roi{r[0], r[1], r[2], r[3]};
  if (!(roi.w > 0) || !(roi.h > 0)) v.Fail("width and height must be positive");
  if (roi.x < 0 || roi.y < 0 || roi.x + roi.w > width || roi.y + roi.h > height) {
    std::ostringstream s;
    s << "[" << roi.x << ", " << roi.y << ", " << roi.w << ", " << roi.h << "] is not inside the "
      << width << "x" << height << " image";
    v.Fail(s.str());
  }
  return roi;
}

}  // namespace

const std::vector<AprilTagFamilyInfo>& AprilTagFamilies() {
  static const std::vector<AprilTagFamilyInfo> families = {
      {"tag36h11", 587},           {"tag25h9", 35},           {"tag16h5", 30},
      {"tagCircle21h7", 38},       {"tagCircle49h12", 65535}, {"tagStandard41h12", 2115},
      {"tagStandard52h13", 48714}, {"tagCustom48h12", 42211}};
  return families;
}

BoardSpec ParseBoardSpec(const JsonView& board, std::vector<std::string>* warnings) {
  BoardSpec spec;
  const std::string type = board.Get("type").String();
  if (type == "checkerboard") {
    spec.type = BoardSpec::Type::kCheckerboard;
    AddUnknown(board, {"type", "inner_corners", "square_mm", "image"}, warnings);
    const JsonView corners = board.Get("inner_corners");
    if (corners.Size() != 2) corners.Fail("expected [cols, rows]");
    spec.checkerboard.cols = corners.At(0).IntInRange(2, 200);
    spec.checkerboard.rows = corners.At(1).IntInRange(2, 200);
    spec.checkerboard.square_mm = board.Get("square_mm").PositiveNumber();
  } else if (type == "apriltag_grid") {
    spec.type = BoardSpec::Type::kAprilTagGrid;
    AddUnknown(board, {"type", "family", "cols", "rows", "tag_mm", "gap_mm", "first_id", "image"},
               warnings);
    AprilTagGridSpec& g = spec.apriltag_grid;
    if (auto f = board.Find("family")) {
      g.family = f->String();
      const auto& fams = AprilTagFamilies();
      if (std::none_of(fams.begin(), fams.end(),
                       [&](const AprilTagFamilyInfo& i) { return g.family == i.name; })) {
        std::string names;
        for (const auto& i : fams) names += std::string(names.empty() ? "" : ", ") + i.name;
        f->Fail("unknown AprilTag family \"" + g.family + "\" (known: " + names + ")");
      }
    }
    g.cols = board.Get("cols").IntInRange(1, 1000);
    g.rows = board.Get("rows").IntInRange(1, 1000);
    g.tag_mm = board.Get("tag_mm").PositiveNumber();
    g.gap_mm = board.Get("gap_mm").NumberInRange(0, 1000);
    if (auto f = board.Find("first_id")) g.first_id = f->IntInRange(0, 1 << 20);
    if (g.cols * g.rows < 2) board.Fail("an AprilTag grid needs at least 2 tags");
    int codes = 0;
    for (const auto& i : AprilTagFamilies()) {
      if (g.family == i.name) codes = i.codes;
    }
    if (g.first_id + g.cols * g.rows > codes) {
      board.Fail("ids " + std::to_string(g.first_id) + ".." +
                 std::to_string(g.first_id + g.cols * g.rows - 1) + " exceed family " + g.family +
                 " (" + std::to_string(codes) + " codes)");
    }
  } else {
    board.Get("type").Fail("expected \"checkerboard\" or \"apriltag_grid\", got \"" + type + "\"");
  }
  return spec;
}

OrderedJson BoardSpecToJson(const BoardSpec& board) {
  OrderedJson j;
  if (board.type == BoardSpec::Type::kCheckerboard) {
    j["type"] = "checkerboard";
    j["inner_corners"] = {board.checkerboard.cols, board.checkerboard.rows};
    j["square_mm"] = board.checkerboard.square_mm;
  } else {
    const AprilTagGridSpec& g = board.apriltag_grid;
    j["type"] = "apriltag_grid";
    j["family"] = g.family;
    j["cols"] = g.cols;
    j["rows"] = g.rows;
    j["tag_mm"] = g.tag_mm;
    j["gap_mm"] = g.gap_mm;
    j["first_id"] = g.first_id;
  }
  return j;
}

const char* ImageRoleName(ImageRole role) { return role == ImageRole::kFit ? "fit" : "validation"; }

const GazeEntry& Session::Neutral() const {
  for (const GazeEntry& e : images) {
    if (e.gaze_deg == 0) return e;
  }
  throw std::logic_error("Session::Neutral: validated session has no 0° image");
}

bool SessionLoadOptions::IsValid(std::string* why) const {
  if (!image.IsValid(why)) return false;
  if (!(max_abs_gaze_deg > 0 && max_abs_gaze_deg <= 90)) {
    if (why) *why = "max_abs_gaze_deg must be in (0, 90]";
    return false;
  }
  return true;
}

Session LoadSession(const fs::path& path, const SessionLoadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SessionLoadOptions: " + why);
  const Json doc = ReadJsonDocument(path, "lidcal.session", 1);
  const JsonView root(doc, path.string());
  const fs::path base = path.has_parent_path() ? path.parent_path() : fs::path(".");

  Session s;
  s.manifest_path = path;
  AddUnknown(root,
             {"format", "subject", "board", "images", "eyes", "rig_definition", "mesh", "eyeballs",
              "mesh_units"},
             &s.warnings);
  if (auto subject = root.Find("subject")) s.subject = subject->String();

  // Board.
  const JsonView board = root.Get("board");
  s.board = ParseBoardSpec(board, &s.warnings);
  const JsonView board_image = board.Get("image");
  std::vector<JsonView> board_fields;
  if (board_image.IsArray()) {
    if (board_image.Size() == 0) board_image.Fail("expected at least one board photo");
    board_fields = board_image.Elements();
  } else {
    board_fields.push_back(board_image);
  }
  for (const JsonView& f : board_fields) {
    s.board_images.push_back(ResolvePath(f, base));
    CheckImageFile(f, s.board_images.back(), options.image);
  }

  // Gaze images.
  const JsonView images = root.Get("images");
  if (images.Size() == 0) images.Fail("expected at least one gaze image");
  std::map<std::pair<int, double>, std::string> seen;  // (role, angle) -> field
  std::string neutral_field;
  std::string size_field;
  for (const JsonView& entry : images.Elements()) {
    AddUnknown(entry, {"file", "gaze_deg", "role", "note"}, &s.warnings);  // note: free text
    GazeEntry g;
    const JsonView gaze = entry.Get("gaze_deg");
    g.gaze_deg = gaze.NumberInRange(-options.max_abs_gaze_deg, options.max_abs_gaze_deg);
    if (g.gaze_deg == 0) g.gaze_deg = 0;  // fold -0 into 0
    if (auto role = entry.Find("role")) {
      const std::string r = role->String();
      if (r == "fit") {
        g.role = ImageRole::kFit;
      } else if (r == "validation") {
        g.role = ImageRole::kValidation;
      } else {
        role->Fail("expected \"fit\" or \"validation\", got \"" + r + "\"");
      }
    }
    if (g.gaze_deg == 0) {
      if (!neutral_field.empty()) {
        gaze.Fail("a second 0° image (" + neutral_field +
                  " is one); exactly one image has gaze_deg 0");
      }
      if (g.role != ImageRole::kFit) entry.Get("role").Fail("the 0° image must have role \"fit\"");
      neutral_field = entry.path();
    }
    const auto key = std::make_pair(static_cast<int>(g.role), g.gaze_deg);
    if (auto it = seen.find(key); it != seen.end()) {
      gaze.Fail(FormatDeg(g.gaze_deg) + " is already given by " + it->second + " (role " +
                ImageRoleName(g.role) +
                "); list several photos of one angle as \"file\": [\"a.jpg\", \"b.jpg\"]");
    }
    seen[key] = entry.path();

    const JsonView file = entry.Get("file");
    std::vector<JsonView> file_fields;
    if (file.IsArray()) {
      if (file.Size() == 0) file.Fail("expected at least one file");
      file_fields = file.Elements();
    } else {
      file_fields.push_back(file);
    }
    for (const JsonView& f : file_fields) {
      g.files.push_back(ResolvePath(f, base));
      const ImageInfo info = CheckImageFile(f, g.files.back(), options.image);
      if (size_field.empty()) {
        s.image_width = info.width;
        s.image_height = info.height;
        size_field = f.path();
      } else if (info.width != s.image_width || info.height != s.image_height) {
        f.Fail(std::to_string(info.width) + "x" + std::to_string(info.height) + " differs from " +
               size_field + " (" + std::to_string(s.image_width) + "x" +
               std::to_string(s.image_height) + "); gaze photos must come from one fixed camera");
      }
    }
    s.images.push_back(std::move(g));
  }
  if (neutral_field.empty()) images.Fail("no image has gaze_deg 0; exactly one is required");

  // Eye ROIs.
  if (auto eyes = root.Find("eyes")) {
    AddUnknown(*eyes, {"right", "left"}, &s.warnings);
    for (const char* side : {"right", "left"}) {
      if (auto eye = eyes->Find(side)) {
        AddUnknown(*eye, {"roi"}, &s.warnings);
        const RoiPx roi = ParseRoi(eye->Get("roi"), s.image_width, s.image_height);
        (std::string(side) == "right" ? s.eyes.right : s.eyes.left) = roi;
      }
    }
    if (s.eyes.right && s.eyes.left &&
        s.eyes.right->x + s.eyes.right->w / 2 >= s.eyes.left->x + s.eyes.left->w / 2) {
      eyes->Get("right").Get("roi").Fail(
          "lies right of eyes.left.roi; \"right\" is the subject's right eye, which appears on "
          "the image left (DESIGN.md)");
    }
  }

  // Rig definition (checked for presence here; its contents belong to `fit`).
  if (auto rig = root.Find("rig_definition")) {
    const fs::path p = ResolvePath(*rig, base);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) rig->Fail("file not found: " + p.string());
    s.rig_definition = p;
  }
  // Or a face mesh for `run` to place the muscles on.
  if (auto mesh = root.Find("mesh")) {
    if (s.rig_definition) mesh->Fail("give rig_definition or mesh, not both");
    const fs::path p = ResolvePath(*mesh, base);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) mesh->Fail("file not found: " + p.string());
    s.mesh = p;
  }
  if (auto eyes = root.Find("eyeballs")) {
    if (!s.mesh) eyes->Fail("needs \"mesh\" (the face mesh the eyeballs belong to)");
    const fs::path p = ResolvePath(*eyes, base);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) eyes->Fail("file not found: " + p.string());
    s.eyeballs = p;
  }
  if (auto units = root.Find("mesh_units")) {
    s.mesh_units = units->String();
    if (s.mesh_units != "mm" && s.mesh_units != "cm" && s.mesh_units != "m")
      units->Fail("expected \"mm\", \"cm\" or \"m\", got \"" + s.mesh_units + "\"");
  }
  return s;
}

}  // namespace lidcal
