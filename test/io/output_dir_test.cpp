// src/io: files written atomically and output directories staged, checked on the file system
// itself (directory listings, bytes read back with plain streams), never through the code under
// test. A failure leaves the previous file or directory whole and no temporary behind.
#include "io/output_dir.hpp"

#include <sys/resource.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "support/files.hpp"
#include "support/scratch.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::ScratchDir;
using testing::WriteText;

// The names in `dir`, as a set: what a user would see with ls -A.
std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// Bytes no text mode would keep: NUL, CR LF, high bytes.
const std::string kBinary = std::string("a\0b\r\n\xff\xfe end", 11);

TEST(WriteFileAtomic, WritesTheBytesExactlyAndLeavesNoTemporary) {
  const ScratchDir dir("io_write");
  WriteFileAtomic(dir / "out.bin", kBinary);
  EXPECT_EQ(ReadText(dir / "out.bin"), kBinary);
  EXPECT_EQ(Listing(dir.path()), std::set<std::string>{"out.bin"});
}

TEST(WriteFileAtomic, ReplacesAnExistingFileWhole) {
  const ScratchDir dir("io_replace");
  WriteText(dir / "f.txt", std::string(10000, 'o'));  // longer than the new text: no tail may stay
  WriteFileAtomic(dir / "f.txt", "new\n");
  EXPECT_EQ(ReadText(dir / "f.txt"), "new\n");
  EXPECT_EQ(Listing(dir.path()), std::set<std::string>{"f.txt"});
}

TEST(WriteFileAtomic, InAMissingDirectoryThrowsNamingThePathAndCreatesNothing) {
  const ScratchDir dir("io_missing");
  try {
    WriteFileAtomic(dir / "no" / "f.txt", "x");
    ADD_FAILURE() << "wrote into a directory that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "no" / "f.txt").string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOENT)), std::string::npos) << e.what();
  }
  EXPECT_TRUE(Listing(dir.path()).empty());
}

// rename() cannot put a file over a directory: the directory stays and no temporary is left.
TEST(WriteFileAtomic, OntoADirectoryThrowsAndLeavesTheDirectoryAndNoTemporary) {
  const ScratchDir dir("io_onto_dir");
  fs::create_directories(dir / "taken" / "inside");
  EXPECT_ANY_THROW(WriteFileAtomic(dir / "taken", "x"));
  EXPECT_TRUE(fs::is_directory(dir / "taken" / "inside"));
  EXPECT_EQ(Listing(dir.path()), std::set<std::string>{"taken"});
}

// A write that fails part way (the file-size limit, as a full disk would): the old file keeps
// its bytes, and the half-written temporary is gone.
TEST(WriteFileAtomic, AWriteThatFailsHalfWayLeavesTheOldFileAndNoTemporary) {
  const ScratchDir dir("io_half");
  WriteText(dir / "f.txt", "old\n");
  std::signal(SIGXFSZ, SIG_IGN);  // write() then fails with EFBIG instead of killing the test
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    WriteFileAtomic(dir / "f.txt", std::string(100000, 'n'));
  } catch (const std::runtime_error& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find(std::strerror(EFBIG)), std::string::npos) << e.what();
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  EXPECT_TRUE(threw);
  EXPECT_EQ(ReadText(dir / "f.txt"), "old\n");
  EXPECT_EQ(Listing(dir.path()), std::set<std::string>{"f.txt"});
}

TEST(StagedOutputDir, NothingIsInTheFinalDirectoryUntilCommit) {
  const ScratchDir dir("io_stage");
  const fs::path out = dir / "out";
  WriteText(dir / "keep", "");
  fs::create_directories(out);
  WriteText(out / "old.csv", "previous run\n");
  {
    StagedOutputDir staged(out);
    staged.WriteFile("a.csv", "1\n");
    staged.WriteFile("b.json", kBinary);
    EXPECT_EQ(Listing(out), std::set<std::string>{"old.csv"});  // the previous run, as it was
    EXPECT_EQ(ReadText(out / "old.csv"), "previous run\n");
    staged.Commit();
  }
  EXPECT_EQ(Listing(out), (std::set<std::string>{"a.csv", "b.json"}));
  EXPECT_EQ(ReadText(out / "b.json"), kBinary);
  EXPECT_EQ(Listing(dir.path()), (std::set<std::string>{"keep", "out"}));  // no staging or old copy beside it
}

TEST(StagedOutputDir, WithoutCommitThePreviousDirectoryStaysAndTheStagingGoes) {
  const ScratchDir dir("io_abandon");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  WriteText(out / "summary.json", "{}\n");
  try {
    StagedOutputDir staged(out);
    staged.WriteFile("summary.json", "half");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(ReadText(out / "summary.json"), "{}\n");
  EXPECT_EQ(Listing(dir.path()), std::set<std::string>{"out"});
}

TEST(StagedOutputDir, CreatesTheParentsOfANewDirectory) {
  const ScratchDir dir("io_parents");
  const fs::path out = dir / "a" / "b" / "out";
  StagedOutputDir staged(out);
  staged.WriteFile("x.txt", "x");
  staged.Commit();
  EXPECT_EQ(ReadText(out / "x.txt"), "x");
  EXPECT_EQ(Listing(dir / "a" / "b"), std::set<std::string>{"out"});
}

// --out naming an existing file is a mistake, not a directory to replace: the file stays.
TEST(StagedOutputDir, RefusesAPathThatIsAFileAndLeavesTheFile) {
  const ScratchDir dir("io_file");
  WriteText(dir / "notes.txt", "mine\n");
  try {
    StagedOutputDir staged(dir / "notes.txt");
    staged.WriteFile("summary.json", "{}");
    staged.Commit();
    ADD_FAILURE() << "replaced a file with an output directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "notes.txt").string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a directory"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ReadText(dir / "notes.txt"), "mine\n");
  EXPECT_EQ(Listing(dir.path()), std::set<std::string>{"notes.txt"});
}

}  // namespace
}  // namespace pevsched
