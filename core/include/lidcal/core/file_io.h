// Whole-file reads with size limits, and atomic writes.
//
// Every output lidcal writes goes through WriteFileAtomic: the bytes go to a
// temporary file in the destination folder, are flushed to disk, and the
// temporary is renamed over the destination. A reader therefore sees either the
// old file, the complete new file, or no file; never a half-written one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lidcal {

// Default ceiling for files lidcal reads whole (images and JSON): 1 GiB.
inline constexpr std::uint64_t kDefaultMaxFileBytes = std::uint64_t{1} << 30;

// Reads the whole file at `path`. Throws InputError (naming the file) when it is
// missing, not a regular file, unreadable, empty (unless `allow_empty`) or larger
// than `max_bytes`.
std::string ReadFileBytes(const std::filesystem::path& path,
                          std::uint64_t max_bytes = kDefaultMaxFileBytes, bool allow_empty = false);

// Writes `bytes` to `path` atomically (temporary file in the same folder, fsync,
// rename). Throws OutputError naming `path` when the folder is missing or not
// writable, or the disk is full; the temporary file is removed in every case.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes);

// Several outputs that appear together or not at all. Add() writes each file's
// bytes to a temporary beside its destination (flushed to disk); Commit()
// renames them all into place. A batch destroyed without Commit() (an error on
// the way) removes its temporaries, so a failed command leaves nothing behind.
class OutputBatch {
 public:
  OutputBatch() = default;
  ~OutputBatch();
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  // Throws OutputError naming `path`.
  void Add(const std::filesystem::path& path, std::string_view bytes);
  void Commit();

 private:
  struct Pending {
    std::string temp;
    std::filesystem::path path;
  };
  std::vector<Pending> pending_;
};

// Lower-case hex SHA-256 of `bytes` (FIPS 180-4), for provenance records.
std::string Sha256Hex(std::string_view bytes);

}  // namespace lidcal
