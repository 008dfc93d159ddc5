// Each party's key file (src/transport/fleet_key.hpp): pev-keygen's directory holds one file a
// party, each with what that party needs and none of another party's secrets; files are mode
// 0600 in a 0700 directory, never replaced, and refused when exposed, symlinked or malformed.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/files.hpp"
#include "support/scratch.hpp"
#include "transport/fleet_key.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

std::string Hex(const uint8_t* p, size_t n) {
  std::ostringstream s;
  for (size_t i = 0; i < n; ++i) s << "0123456789abcdef"[p[i] >> 4] << "0123456789abcdef"[p[i] & 15];
  return s.str();
}

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::Scratch("keys");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Dir() const { return (dir_ / "keys").string(); }
  fs::path dir_;
};

// The secrets of a fleet, each with the parties entitled to it: the grid's signing key (the
// grid alone), and the key of each pair {a, b} (a and b alone). Every file is then checked
// against that list, as text: a secret's hex appears in exactly its holders' files.
TEST_F(KeyFile, EachPartysFileHoldsItsOwnSecretsAndNoOneElses) {
  constexpr int n = 6;
  fs::create_directories(dir_);
  const KeyFileResult w = WriteFleetKeyDir(Dir(), n, 3);
  ASSERT_EQ(w.status, KeyFileStatus::kOk) << w.error;
  struct stat st {};
  ASSERT_EQ(::stat(Dir().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  std::vector<PartyKeys> read;
  std::vector<std::string> text;
  for (int p = 0; p <= n; ++p) {
    const std::string path = PartyKeyFile(Dir(), p, n);
    ASSERT_EQ(::stat(path.c_str(), &st), 0) << path;
    EXPECT_EQ(st.st_mode & 0777, 0600u) << path;
    const KeyFileResult r = ReadPartyKeys(path);
    ASSERT_EQ(r.status, KeyFileStatus::kOk) << r.error;
    EXPECT_EQ(r.keys.party, p);
    EXPECT_EQ(r.keys.stations, n);
    EXPECT_EQ(r.keys.epoch, 3u);
    read.push_back(r.keys);
    text.push_back(testing::ReadText(path));
  }
  const PartyKeys& grid = read[n];
  ASSERT_TRUE(grid.grid_secret.has_value());
  const std::string grid_secret = Hex(grid.grid_secret->data(), 32);  // the seed half of it
  std::set<std::string> distinct;
  for (int p = 0; p <= n; ++p) {
    EXPECT_EQ(read[p].grid_public, grid.grid_public) << "every party verifies the one grid key";
    EXPECT_EQ(text[p].find(grid_secret) != std::string::npos, p == n) << "grid secret in party " << p;
    EXPECT_EQ(read[p].grid_secret.has_value(), p == n);
    for (int a = 0; a <= n; ++a)
      for (int b = a + 1; b <= n; ++b) {
        // Both holders read the same key; only they hold it.
        const PairKey* ka = read[a].With(b);
        ASSERT_NE(ka, nullptr);
        ASSERT_NE(read[b].With(a), nullptr);
        EXPECT_EQ(*ka, *read[b].With(a));
        const bool holds = p == a || p == b;
        EXPECT_EQ(text[p].find(Hex(ka->data(), ka->size())) != std::string::npos, holds)
            << "the key of {" << a << ", " << b << "} in party " << p << "'s file";
        if (p == 0) distinct.insert(Hex(ka->data(), ka->size()));
      }
    EXPECT_EQ(read[p].With(p) != nullptr, p == n) << "no key with oneself, but the grid's (for the benchmark)";
  }
  EXPECT_EQ(distinct.size(), static_cast<size_t>((n + 1) * n / 2)) << "every pair's key drawn afresh";
  const KeyFileResult again = WriteFleetKeyDir(Dir(), n, 3);
  EXPECT_EQ(again.status, KeyFileStatus::kUnwritable);
  EXPECT_EQ(testing::ReadText(PartyKeyFile(Dir(), n, n)), text[n]) << "an existing key file must never be replaced";
}

TEST_F(KeyFile, RevokingRewritesOnlyTheGridsListAndKeepsItPrivate) {
  fs::create_directories(dir_);
  ASSERT_EQ(WriteFleetKeyDir(Dir(), 4, 1).status, KeyFileStatus::kOk);
  const std::string grid = PartyKeyFile(Dir(), 4, 4);
  const PartyKeys before = ReadPartyKeys(grid).keys;
  ASSERT_EQ(RevokeStation(grid, 2).status, KeyFileStatus::kOk);
  ASSERT_EQ(RevokeStation(grid, 0).status, KeyFileStatus::kOk);
  ASSERT_EQ(RevokeStation(grid, 2).status, KeyFileStatus::kOk);  // once is enough
  const KeyFileResult after = ReadPartyKeys(grid);
  ASSERT_EQ(after.status, KeyFileStatus::kOk) << after.error;
  EXPECT_EQ(after.keys.revoked, (std::vector<int32_t>{0, 2}));
  EXPECT_EQ(after.keys.pair, before.pair);
  EXPECT_EQ(after.keys.grid_secret, before.grid_secret);
  struct stat st {};
  ASSERT_EQ(::stat(grid.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_NE(RevokeStation(grid, 4).status, KeyFileStatus::kOk) << "the grid is no station";
  EXPECT_NE(RevokeStation(PartyKeyFile(Dir(), 1, 4), 2).status, KeyFileStatus::kOk) << "a station's file has no list";
}

TEST_F(KeyFile, ExposedMissingMalformedAndSymlinkedFilesAreRefusedByName) {
  fs::create_directories(dir_);
  ASSERT_EQ(WriteFleetKeyDir(Dir(), 2, 1).status, KeyFileStatus::kOk);
  const std::string path = PartyKeyFile(Dir(), 1, 2);
  for (mode_t mode : {0644, 0640, 0604, 0660}) {
    ::chmod(path.c_str(), mode);
    const KeyFileResult r = ReadPartyKeys(path);
    EXPECT_EQ(r.status, KeyFileStatus::kExposed) << std::oct << mode;
    EXPECT_NE(r.error.find(path), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("0600"), std::string::npos) << r.error;
  }
  ::chmod(path.c_str(), 0600);
  const std::string link = (dir_ / "link.key").string();
  fs::create_symlink(path, link);
  EXPECT_NE(ReadPartyKeys(link).status, KeyFileStatus::kOk);
  const KeyFileResult missing = ReadPartyKeys((dir_ / "none.key").string());
  EXPECT_EQ(missing.status, KeyFileStatus::kMissing);
  EXPECT_NE(missing.error.find("pev-keygen"), std::string::npos) << missing.error;
  // Broken copies of a good file: each names the line at fault.
  const std::string good = testing::ReadText(path);
  std::string after_last = ":";  // the line after the good file's last
  after_last.append(std::to_string(std::count(good.begin(), good.end(), '\n') + 1));
  const std::vector<std::pair<std::string, std::string>> broken = {
      {"", ":1"}, {"pevsched-keys 1\n", ":1"},
      {good.substr(0, good.find("epoch")) + "epoch x\n", ":4"},
      {good + "pair 0 abc\n", after_last},
      {good + "colour red\n", after_last}};
  for (const auto& [text, line] : broken) {
    const fs::path bad = dir_ / "bad.key";
    fs::remove(bad);
    { std::ofstream(bad) << text; }
    ::chmod(bad.c_str(), 0600);
    const KeyFileResult r = ReadPartyKeys(bad.string());
    EXPECT_EQ(r.status, KeyFileStatus::kMalformed) << text;
    EXPECT_NE(r.error.find(bad.string() + line), std::string::npos) << r.error;
  }
}

}  // namespace
}  // namespace pevsched
