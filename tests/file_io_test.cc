#include "lidcal/core/file_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include "lidcal/core/error.h"
#include "test_util.h"

namespace lidcal {
namespace {

TEST(WriteFileAtomic, WritesReplacesAndLeavesNoTemporary) {
  testing::TempDir dir;
  const auto path = dir / "out.json";
  WriteFileAtomic(path, "first");
  WriteFileAtomic(path, "second");
  EXPECT_EQ(testing::ReadFile(path), "second");
  EXPECT_EQ(testing::ListFiles(dir.path()), std::vector<std::string>{"out.json"});
}

TEST(WriteFileAtomic, MissingFolderIsAnOutputError) {
  testing::TempDir dir;
  const auto path = dir.path() / "no_such_folder" / "out.json";
  try {
    WriteFileAtomic(path, "x");
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": output folder '" +
                                         path.parent_path().string() + "' does not exist");
  }
  EXPECT_TRUE(testing::ListFiles(dir.path()).empty());
}

TEST(WriteFileAtomic, DirectoryInTheWayIsAnOutputError) {
  testing::TempDir dir;
  std::filesystem::create_directory(dir / "taken");
  EXPECT_THROW(WriteFileAtomic(dir / "taken", "x"), OutputError);
  EXPECT_EQ(testing::ListFiles(dir.path()), std::vector<std::string>{"taken"});
}

TEST(WriteFileAtomic, ReadOnlyFolderKeepsTheOldFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions are not enforced";
  testing::TempDir dir;
  const auto path = dir / "out.json";
  WriteFileAtomic(path, "old");
  std::filesystem::permissions(
      dir.path(), std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  EXPECT_THROW(WriteFileAtomic(path, "new"), OutputError);
  std::filesystem::permissions(dir.path(), std::filesystem::perms::owner_all);
  EXPECT_EQ(testing::ReadFile(path), "old");
  EXPECT_EQ(testing::ListFiles(dir.path()), std::vector<std::string>{"out.json"});
}

TEST(ReadFileBytes, Errors) {
  testing::TempDir dir;
  EXPECT_THROW(ReadFileBytes(dir / "missing"), InputError);
  EXPECT_THROW(ReadFileBytes(dir.path()), InputError);
  testing::WriteFile(dir / "empty", "");
  try {
    ReadFileBytes(dir / "empty");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "empty").string() + ": file is empty (0 bytes)");
  }
  testing::WriteFile(dir / "big", std::string(100, 'x'));
  EXPECT_THROW(ReadFileBytes(dir / "big", 99), InputError);
  EXPECT_EQ(ReadFileBytes(dir / "big", 100).size(), 100u);
}

TEST(Sha256, KnownVectors) {
  // FIPS 180-4 examples.
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

}  // namespace
}  // namespace lidcal

namespace lidcal {
namespace {

TEST(OutputBatch, AllOrNothing) {
  testing::TempDir dir;
  {
    OutputBatch batch;
    batch.Add(dir / "a.json", "a");
    batch.Add(dir / "b.png", "b");
    EXPECT_THROW(batch.Add(dir.path() / "missing" / "c.json", "c"), OutputError);
    // Destroyed without Commit: nothing appears, no temporary stays.
  }
  EXPECT_TRUE(testing::ListFiles(dir.path()).empty());
  OutputBatch batch;
  batch.Add(dir / "a.json", "a");
  batch.Add(dir / "b.png", "b");
  EXPECT_TRUE(std::filesystem::exists(dir / "a.json") == false);
  batch.Commit();
  EXPECT_EQ(testing::ListFiles(dir.path()), (std::vector<std::string>{"a.json", "b.png"}));
  EXPECT_EQ(testing::ReadFile(dir / "b.png"), "b");
}

}  // namespace
}  // namespace lidcal
