// The catalogue: what a scan of the root lists, symlinks in and out of it,
// and a file swapped between the scan and the open.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

#include "catalogue.h"

namespace ultron::server {
namespace {

class CatalogueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/ultron_catalogue_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    base_ = tmpl;
    root_ = base_ + "/root";
    ::mkdir(root_.c_str(), 0755);
  }
  void TearDown() override { std::system(("rm -rf '" + base_ + "'").c_str()); }

  void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
  std::vector<std::string> names() {
    Result<std::vector<CatalogueEntry>> scan = scan_catalogue(root_);
    EXPECT_TRUE(scan.ok()) << scan.status().message();
    std::vector<std::string> out;
    if (scan.ok())
      for (const CatalogueEntry& e : *scan) out.push_back(e.name);
    std::sort(out.begin(), out.end());
    return out;
  }

  std::string base_, root_;
};

TEST_F(CatalogueTest, ListsUltFilesBelowTheRoot) {
  write(root_ + "/a.ult", "a");
  ::mkdir((root_ + "/sub").c_str(), 0755);
  write(root_ + "/sub/b.ult", "b");
  write(root_ + "/notes.txt", "no");
  write(root_ + "/.hidden.ult", "no");
  ::mkdir((root_ + "/.git").c_str(), 0755);
  write(root_ + "/.git/c.ult", "no");
  write(root_ + "/back\\slash.ult", "no");
  ::mkfifo((root_ + "/fifo.ult").c_str(), 0644);
  EXPECT_EQ(names(), (std::vector<std::string>{"a.ult", "sub/b.ult"}));
}

TEST_F(CatalogueTest, SymlinksOnlyToFilesInsideTheRoot) {
  write(root_ + "/a.ult", "a");
  write(base_ + "/secret.ult", "outside");
  ::mkdir((base_ + "/outdir").c_str(), 0755);
  write(base_ + "/outdir/o.ult", "outside");
  ASSERT_EQ(::symlink("a.ult", (root_ + "/alias.ult").c_str()), 0);
  ASSERT_EQ(::symlink((base_ + "/secret.ult").c_str(), (root_ + "/escape.ult").c_str()), 0);
  ASSERT_EQ(::symlink("../secret.ult", (root_ + "/relative_escape.ult").c_str()), 0);
  ASSERT_EQ(::symlink((base_ + "/outdir").c_str(), (root_ + "/linked_dir").c_str()), 0);
  ASSERT_EQ(::symlink(".", (root_ + "/loop").c_str()), 0);
  ASSERT_EQ(::symlink("missing.ult", (root_ + "/dangling.ult").c_str()), 0);
  EXPECT_EQ(names(), (std::vector<std::string>{"a.ult", "alias.ult"}));
  // The alias is served from its target, inside the root.
  auto scan = scan_catalogue(root_);
  for (const CatalogueEntry& e : *scan)
    if (e.name == "alias.ult") {
      EXPECT_EQ(e.path.substr(e.path.size() - 11), "/root/a.ult");
    }
}

TEST_F(CatalogueTest, RootMustBeADirectory) {
  EXPECT_FALSE(scan_catalogue(base_ + "/nope").ok());
  write(base_ + "/file", "x");
  EXPECT_FALSE(scan_catalogue(base_ + "/file").ok());
}

TEST_F(CatalogueTest, LookupIsByExactName) {
  write(root_ + "/a.ult", "abc");
  Catalogue c;
  c.update(*scan_catalogue(root_));
  EXPECT_TRUE(c.find("a.ult"));
  EXPECT_FALSE(c.find("/a.ult"));
  EXPECT_FALSE(c.find("./a.ult"));
  EXPECT_FALSE(c.find(root_ + "/a.ult"));
  Result<FileStat> st = c.find("a.ult")->stat();
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->size, 3u);
}

TEST_F(CatalogueTest, UpdateKeepsTheSameInodeAndReplacesAnother) {
  write(root_ + "/a.ult", "abc");
  Catalogue c;
  c.update(*scan_catalogue(root_));
  std::shared_ptr<ServedFile> first = c.find("a.ult");
  write(root_ + "/a.ult", "abcdef");  // grows in place: the same file
  c.update(*scan_catalogue(root_));
  EXPECT_EQ(c.find("a.ult"), first);
  write(root_ + "/new.ult", "x");
  ::rename((root_ + "/new.ult").c_str(), (root_ + "/a.ult").c_str());  // replaced: another inode
  c.update(*scan_catalogue(root_));
  EXPECT_NE(c.find("a.ult"), first);
  ::unlink((root_ + "/a.ult").c_str());
  c.update(*scan_catalogue(root_));
  EXPECT_FALSE(c.find("a.ult"));
  EXPECT_EQ(c.size(), 0u);
}

TEST_F(CatalogueTest, AFileSwappedAfterTheScanIsNotOpened) {
  write(root_ + "/a.ult", "abc");
  write(base_ + "/secret.ult", "outside");
  // The scanned inode stays allocated (so no new file can reuse its number).
  ASSERT_EQ(::link((root_ + "/a.ult").c_str(), (base_ + "/keep").c_str()), 0);
  auto scan = scan_catalogue(root_);
  ServedFile f((*scan)[0]);
  ::unlink((root_ + "/a.ult").c_str());
  ASSERT_EQ(::symlink((base_ + "/secret.ult").c_str(), (root_ + "/a.ult").c_str()), 0);
  EXPECT_FALSE(f.stat().ok());  // O_NOFOLLOW
  ServedFile g((*scan)[0]);
  ::unlink((root_ + "/a.ult").c_str());
  write(root_ + "/a.ult", "another inode");
  EXPECT_FALSE(g.stat().ok());  // not the inode the scan saw
}

}  // namespace
}  // namespace ultron::server
