// src/config/read_file: the one way every reader opens an input file. The bytes come back
// exactly; a file that cannot be read is a ConfigError naming the path as resolved, the key that
// named it and the reason as strerror(errno) says it (computed here from the errno value, not
// taken from the code under test).
#include "config/read_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "config/config_error.hpp"
#include "error_of.hpp"
#include "support/files.hpp"
#include "support/scratch.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::WriteText;

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The ConfigError ReadInputFile throws for `path` (fails the test when it throws none).
ConfigError RefusalOf(const std::string& path, const std::string& key, const std::string& how = "") {
  return testing::ErrorOf([&] { ReadInputFile(path, key, how); });
}

TEST(ReadInputFile, ReturnsTheBytesExactly) {
  const ScratchDir dir("read_bytes");
  const std::string bytes("k: v\r\n\0\xff tail", 13);
  WriteText(dir / "in.yaml", bytes);
  EXPECT_EQ(ReadInputFile((dir / "in.yaml").string()), bytes);
  WriteText(dir / "empty", "");
  EXPECT_EQ(ReadInputFile((dir / "empty").string()), "");
}

TEST(ReadInputFile, AMissingFileNamesItsPathTheKeyAndStrerror) {
  const ScratchDir dir("read_missing");
  const std::string path = (dir / "nope.csv").string();
  const ConfigError e = RefusalOf(path, "data.prices", "resolved against the config's folder /c");
  EXPECT_EQ(e.file(), path);
  EXPECT_EQ(e.key(), "data.prices");
  EXPECT_EQ(e.line(), 0);
  const std::string what = e.what();
  EXPECT_TRUE(Contains(what, "key 'data.prices'")) << what;
  EXPECT_TRUE(Contains(what, "cannot open " + path + " (resolved against the config's folder /c): ")) << what;
  EXPECT_TRUE(Contains(what, std::strerror(ENOENT))) << what;
}

TEST(ReadInputFile, APathThroughAFileSaysNotADirectory) {
  const ScratchDir dir("read_enotdir");
  WriteText(dir / "file", "x");
  const std::string what = RefusalOf((dir / "file" / "inner.yaml").string(), "").what();
  EXPECT_TRUE(Contains(what, std::strerror(ENOTDIR))) << what;
}

TEST(ReadInputFile, ADirectoryIsRefusedAsOne) {
  const ScratchDir dir("read_dir");
  fs::create_directories(dir / "data");
  const std::string what = RefusalOf((dir / "data").string(), "data.dir").what();
  EXPECT_TRUE(Contains(what, "cannot open " + (dir / "data").string() + ": it is a directory")) << what;
}

// A relative path is shown as the absolute one it resolved to, so the user sees where it looked.
TEST(ReadInputFile, ARelativePathIsShownResolved) {
  const ScratchDir dir("read_relative");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  const std::string what = RefusalOf("sub/../missing.yaml", "").what();
  fs::current_path(cwd);
  EXPECT_TRUE(Contains(what, "cannot open " + (dir / "missing.yaml").string() + ": ")) << what;
}

TEST(RequireReadable, AgreesWithWhyCannotRead) {
  const ScratchDir dir("read_require");
  WriteText(dir / "ok", "x");
  EXPECT_EQ(WhyCannotRead((dir / "ok").string()), "");
  EXPECT_NO_THROW(RequireReadable((dir / "ok").string(), "k"));
  const std::string missing = (dir / "missing").string();
  const std::string why = WhyCannotRead(missing, "how");
  ASSERT_FALSE(why.empty());
  const ConfigError e = testing::ErrorOf([&] { RequireReadable(missing, "k", "how"); });
  EXPECT_TRUE(Contains(e.what(), why)) << e.what();  // one message, whichever is called
  EXPECT_EQ(e.key(), "k");
}

}  // namespace
}  // namespace pevsched
