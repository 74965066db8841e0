#include "lidcal/core/json_io.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "lidcal/core/error.h"
#include "lidcal/core/file_io.h"

namespace lidcal {

std::string JsonTypeName(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

namespace {

// A value's type and, so that the user sees what was read, its text (cut at
// 40 characters): `a string "+15°"`, `an object {"x":1}`.
std::string Describe(const Json& value) {
  if (value.is_null()) return "null";
  std::string text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return JsonTypeName(value) + " " + text;
}

}  // namespace

JsonView::JsonView(const Json& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

void JsonView::Fail(const std::string& message) const { throw InputError(file_, path_, message); }

void JsonView::ExpectObject() const {
  if (!value_->is_object()) Fail("expected an object, got " + Describe(*value_));
}

std::string JsonView::ChildPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool JsonView::Has(std::string_view key) const {
  return value_->is_object() && value_->contains(key);
}

JsonView JsonView::Get(std::string_view key) const {
  ExpectObject();
  auto it = value_->find(key);
  if (it == value_->end()) throw InputError(file_, ChildPath(key), "missing field");
  return JsonView(*it, file_, ChildPath(key));
}

std::optional<JsonView> JsonView::Find(std::string_view key) const {
  ExpectObject();
  auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonView(*it, file_, ChildPath(key));
}

size_t JsonView::Size() const {
  if (!value_->is_array()) Fail("expected an array, got " + Describe(*value_));
  return value_->size();
}

JsonView JsonView::At(size_t index) const {
  if (index >= Size()) Fail("has no element " + std::to_string(index));
  return JsonView((*value_)[index], file_, path_ + "[" + std::to_string(index) + "]");
}

std::vector<JsonView> JsonView::Elements() const {
  std::vector<JsonView> out;
  const size_t n = Size();
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(At(i));
  return out;
}

double JsonView::Number() const {
  if (!value_->is_number()) Fail("expected a number, got " + Describe(*value_));
  const double v = value_->get<double>();
  if (!std::isfinite(v)) Fail("expected a finite number");
  return v;
}

namespace {
std::string Fmt(double v) {
  std::ostringstream s;
  s << std::setprecision(15) << v;
  return s.str();
}
}  // namespace

double JsonView::NumberInRange(double lo, double hi) const {
  const double v = Number();
  if (v < lo || v > hi) {
    Fail("value " + Fmt(v) + " is out of range [" + Fmt(lo) + ", " + Fmt(hi) + "]");
  }
  return v;
}

double JsonView::PositiveNumber() const {
  const double v = Number();
  if (!(v > 0)) Fail("expected a positive number, got " + Fmt(v));
  return v;
}

int JsonView::Int() const {
  const double v = Number();
  if (v != std::floor(v)) Fail("expected a whole number, got " + Fmt(v));
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    Fail("whole number " + Fmt(v) + " is out of range");
  }
  return static_cast<int>(v);
}

int JsonView::IntInRange(int lo, int hi) const {
  const int v = Int();
  if (v < lo || v > hi) {
    Fail("value " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " +
         std::to_string(hi) + "]");
  }
  return v;
}

std::string JsonView::String() const {
  if (!value_->is_string()) Fail("expected a string, got " + Describe(*value_));
  return value_->get<std::string>();
}

bool JsonView::Bool() const {
  if (!value_->is_boolean()) Fail("expected true or false, got " + Describe(*value_));
  return value_->get<bool>();
}

std::vector<double> JsonView::Numbers(size_t expected_count) const {
  const size_t n = Size();
  if (n != expected_count) {
    Fail("expected an array of " + std::to_string(expected_count) + " numbers, got " +
         std::to_string(n) + " elements");
  }
  std::vector<double> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(At(i).Number());
  return out;
}

std::vector<std::string> JsonView::UnknownMembers(
    std::initializer_list<std::string_view> known) const {
  ExpectObject();
  std::vector<std::string> out;
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    bool found = false;
    for (std::string_view k : known) found = found || it.key() == k;
    if (!found) out.push_back(ChildPath(it.key()));
  }
  return out;
}

Json ParseJson(std::string_view text, const std::string& file) {
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {
    // nlohmann's text starts with "[json.exception.parse_error.101] "; keep the rest.
    std::string msg = e.what();
    const auto pos = msg.find("] ");
    if (pos != std::string::npos) msg = msg.substr(pos + 2);
    throw InputError(file, "", "malformed JSON: " + msg);
  }
}

Json ReadJsonDocument(const std::filesystem::path& path, std::string_view format_name,
                      int supported_major) {
  return ParseJsonDocument(ReadFileBytes(path, kMaxJsonBytes), path.string(), format_name,
                           supported_major);
}

namespace {

// The kind of image `bytes` start like ("JPEG", "PNG", ...), or empty: a photo
// given where a JSON file belongs is named as such, not as malformed JSON.
std::string ImageKind(std::string_view bytes) {
  const auto starts = [&](std::string_view magic) {
    return bytes.substr(0, magic.size()) == magic;
  };
  if (starts("\xFF\xD8\xFF")) return "JPEG";
  if (starts("\x89PNG\r\n\x1A\n")) return "PNG";
  if (starts("II*") || starts("MM\0*")) return "TIFF";
  if (starts("BM")) return "BMP";
  if (starts("P5") || starts("P6")) return "PNM";
  return "";
}

}  // namespace

Json ParseJsonDocument(std::string_view bytes, const std::string& file,
                       std::string_view format_name, int supported_major) {
  if (const std::string kind = ImageKind(bytes); !kind.empty()) {
    throw InputError(file, "",
                     "is a " + kind + " image, not " +
                         (format_name == "lidcal.session"
                              ? std::string("a session manifest: give the session folder or its "
                                            "session.json")
                              : "a " + std::string(format_name) + " JSON file"));
  }
  Json doc = ParseJson(bytes, file);
  const JsonView root(doc, file);
  if (!root.IsObject()) root.Fail("expected a JSON object, got " + JsonTypeName(doc));
  const std::string expected = std::string(format_name) + "/" + std::to_string(supported_major);
  const std::string format = root.Get("format").String();
  const auto slash = format.rfind('/');
  const std::string name = slash == std::string::npos ? format : format.substr(0, slash);
  if (name != format_name) {
    root.Get("format").Fail("expected \"" + expected + "\", got \"" + format + "\"");
  }
  if (format != expected) {
    root.Get("format").Fail("version \"" + format + "\" is not supported (this lidcal reads \"" +
                            expected + "\")");
  }
  return doc;
}

double RoundTo(double v, double unit) {
  double r = std::round(v / unit) * unit;
  if (unit < 1) {
    // k / 10^n is correctly rounded; k × 10^-n is not (10^-n is inexact).
    const double inverse = std::round(1 / unit);
    if (std::abs(inverse * unit - 1) < 1e-12) r = std::round(v * inverse) / inverse;
  }
  return r == 0 ? 0.0 : r;  // no "-0.0" in the output
}

std::string DumpJson(const OrderedJson& document) {
  // Walk once to reject non-finite numbers: nlohmann would print them as null.
  std::vector<const OrderedJson*> stack = {&document};
  while (!stack.empty()) {
    const OrderedJson* v = stack.back();
    stack.pop_back();
    if (v->is_number_float() && !std::isfinite(v->get<double>())) {
      throw std::logic_error("DumpJson: non-finite number in output");
    }
    if (v->is_structured()) {
      for (const auto& child : *v) stack.push_back(&child);
    }
  }
  return document.dump(2) + "\n";
}

void WriteJsonFile(const std::filesystem::path& path, const OrderedJson& document) {
  WriteFileAtomic(path, DumpJson(document));
}

}  // namespace lidcal
