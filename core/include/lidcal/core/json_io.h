// Reading and writing lidcal's JSON files.
//
// Every file carries "format": "<name>/<major>" (DESIGN.md). ReadJsonDocument
// checks it; JsonView walks the document and throws an InputError whose text
// names the file and the field path, e.g.
//   session.json: images[2].gaze_deg: expected a number, got a string
// Output goes through DumpJson, which is deterministic: members keep insertion
// order, numbers print as the shortest text that reads back to the same double.
#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace lidcal {

using Json = nlohmann::json;                 // parsed input
using OrderedJson = nlohmann::ordered_json;  // output, members in insertion order

// Largest JSON file lidcal reads: 256 MiB.
inline constexpr std::uint64_t kMaxJsonBytes = std::uint64_t{256} << 20;

// A read-only view of one value inside a parsed document, with its path.
// Accessors check the type and throw InputError(file, path, ...) on mismatch.
class JsonView {
 public:
  JsonView(const Json& value, std::string file, std::string path = "");

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const Json& json() const { return *value_; }

  bool IsNull() const { return value_->is_null(); }
  bool IsArray() const { return value_->is_array(); }
  bool IsString() const { return value_->is_string(); }
  bool IsObject() const { return value_->is_object(); }

  // Object members. Get throws "missing field" when absent; Find returns nullopt.
  bool Has(std::string_view key) const;
  JsonView Get(std::string_view key) const;
  std::optional<JsonView> Find(std::string_view key) const;

  // Array elements. Size throws unless this is an array.
  size_t Size() const;
  JsonView At(size_t index) const;
  std::vector<JsonView> Elements() const;

  // Scalars. Number() rejects NaN/infinity (JSON cannot hold them, but some
  // writers emit 1e999); Int() rejects fractions and values outside int range.
  double Number() const;
  double NumberInRange(double lo, double hi) const;  // lo <= x <= hi
  double PositiveNumber() const;                     // 0 < x < inf
  int Int() const;
  int IntInRange(int lo, int hi) const;
  std::string String() const;
  bool Bool() const;
  // A fixed-length array of numbers, e.g. [x, y] or [x, y, w, h].
  std::vector<double> Numbers(size_t expected_count) const;

  // Members not in `known`, as "path.member" strings (for "unknown field" warnings).
  std::vector<std::string> UnknownMembers(std::initializer_list<std::string_view> known) const;

  // Throws InputError(file, path, message).
  [[noreturn]] void Fail(const std::string& message) const;

 private:
  void ExpectObject() const;
  std::string ChildPath(std::string_view key) const;
  const Json* value_;
  std::string file_;
  std::string path_;
};

// The JSON type name used in messages: "a number", "a string", "an object", ...
std::string JsonTypeName(const Json& value);

// Reads and parses `path` (size-limited); requires an object whose "format" is
// "<format_name>/<major>" with major == `supported_major`. Throws InputError.
Json ReadJsonDocument(const std::filesystem::path& path, std::string_view format_name,
                      int supported_major);

// As ReadJsonDocument, on bytes already read (e.g. to hash them too).
Json ParseJsonDocument(std::string_view bytes, const std::string& file,
                       std::string_view format_name, int supported_major);

// Parses JSON text (for tests and stdin); `file` names it in errors.
Json ParseJson(std::string_view text, const std::string& file);

// `v` rounded to a multiple of `unit` (1e-3, 0.5, 10 ...). For a unit under 1
// the result is the double nearest the decimal (353.287, not
// 353.28700000000003), so that JSON prints it as short as it reads; zero is
// never negative.
double RoundTo(double v, double unit);

// Deterministic text: 2-space indent, trailing newline. Throws std::logic_error
// if the document holds a NaN or infinity (a bug in the writer, not user input).
std::string DumpJson(const OrderedJson& document);

// DumpJson + WriteFileAtomic.
void WriteJsonFile(const std::filesystem::path& path, const OrderedJson& document);

}  // namespace lidcal
