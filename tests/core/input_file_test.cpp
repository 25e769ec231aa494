#include "sarbench/core/input_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "sarbench/core/error.hpp"
#include "tests/test_support.hpp"

namespace sarbench {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

std::string error_of(const std::string& path) {
  try {
    read_input_file(path, "suite file");
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path);
    return e.what();
  }
  return "no error";
}

TEST(InputFile, ReadsRegularFilesAndSymlinksToThem) {
  TempDir tmp;
  std::ofstream(tmp.file("a.json"), std::ios::binary) << "{}\n";
  EXPECT_EQ(read_input_file(tmp.file("a.json")), "{}\n");
  fs::create_symlink(tmp.file("a.json"), tmp.file("link.json"));
  EXPECT_EQ(read_input_file(tmp.file("link.json")), "{}\n");
}

TEST(InputFile, RefusesWhatIsNotARegularFile) {
  TempDir tmp;
  EXPECT_EQ(error_of(tmp.file("missing.json")), "no such suite file");
  fs::create_symlink(tmp.file("missing.json"), tmp.file("broken.json"));
  EXPECT_EQ(error_of(tmp.file("broken.json")), "no such suite file");
  fs::create_directory(tmp.file("dir.json"));
  EXPECT_EQ(error_of(tmp.file("dir.json")), "is a folder, expected a suite file");
  // A device (read without end before) and a FIFO (a read would block).
  fs::create_symlink("/dev/zero", tmp.file("zero.json"));
  EXPECT_NE(error_of(tmp.file("zero.json")).find("is not a regular file"), std::string::npos);
  ASSERT_EQ(::mkfifo(tmp.file("fifo.json").c_str(), 0600), 0);
  EXPECT_NE(error_of(tmp.file("fifo.json")).find("is not a regular file"), std::string::npos);
}

TEST(InputFile, JsonNestingDepthIgnoresBracketsInStrings) {
  EXPECT_EQ(json_nesting_depth("{}"), 1u);
  EXPECT_EQ(json_nesting_depth(R"({"a": [1, {"b": []}]})"), 4u);
  EXPECT_EQ(json_nesting_depth(R"({"s": "[[[{\"[[" })"), 1u);  // brackets and an escaped quote in a string
  EXPECT_EQ(json_nesting_depth(std::string(100000, '[') + std::string(100000, ']')), 100000u);
  EXPECT_EQ(json_nesting_depth("plain text"), 0u);
}

}  // namespace
}  // namespace sarbench
