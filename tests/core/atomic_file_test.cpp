#include "sarbench/core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "sarbench/core/error.hpp"
#include "tests/test_support.hpp"

namespace sarbench {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

TEST(AtomicFile, CreatesMissingFolders) {
  TempDir tmp;
  const std::string out = tmp.file("out/run/report.json");
  write_file_atomic(out, "{}\n");
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "{}\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp.file("out/run")), fs::directory_iterator{}), 1)
      << "no temporary file is left beside the output";
}

TEST(AtomicFile, AFailedWriteLeavesNeitherFileNorTheFoldersItMade) {
  TempDir tmp;
  EXPECT_THROW(write_file_atomic(tmp.file("a/b/report.json"),
                                 [](std::ostream& os) {
                                   os << "partial";
                                   throw std::runtime_error("writer failed");
                                 }),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(tmp.file("a")));
  // A folder that was there before stays, with its contents.
  fs::create_directories(tmp.file("keep"));
  std::ofstream(tmp.file("keep/other.txt")) << "x";
  EXPECT_THROW(write_file_atomic(tmp.file("keep/new/report.json"),
                                 [](std::ostream&) { throw std::runtime_error("writer failed"); }),
               std::runtime_error);
  EXPECT_TRUE(fs::exists(tmp.file("keep/other.txt")));
  EXPECT_FALSE(fs::exists(tmp.file("keep/new")));
}

TEST(AtomicFile, AFileInTheWayIsAnInputErrorNamingThePath) {
  TempDir tmp;
  std::ofstream(tmp.file("plain")) << "x";
  try {
    write_file_atomic(tmp.file("plain/report.json"), "{}");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("plain/report.json"), std::string::npos) << e.where();
    EXPECT_NE(std::string(e.what()).find("cannot create the folder"), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, OutputPathsAreCheckedWithoutCreatingAnything) {
  TempDir tmp;
  std::ofstream(tmp.file("plain")) << "x";
  const auto refused = [](const std::string& path) -> std::string {
    try {
      check_output_path(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refused(tmp.file("new/deeper/report.json")), "");  // missing folders can be made
  EXPECT_EQ(refused(tmp.file("plain")), "");                   // an existing file is replaced
  EXPECT_EQ(refused("-"), "");
  EXPECT_FALSE(fs::exists(tmp.file("new")));
  EXPECT_NE(refused(tmp.file("plain/sub/report.json")).find("plain is not a folder"), std::string::npos);
  EXPECT_NE(refused(tmp.path()).find("is a folder"), std::string::npos);
  EXPECT_NE(refused("").find("empty"), std::string::npos);
  EXPECT_NO_THROW(check_output_folder(tmp.path()));
  EXPECT_NO_THROW(check_output_folder(tmp.file("new/drawn")));
  EXPECT_THROW(check_output_folder(tmp.file("plain")), InputError);
  EXPECT_THROW(check_output_folder(tmp.file("plain/drawn")), InputError);
}

}  // namespace
}  // namespace sarbench
