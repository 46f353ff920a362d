#pragma once
// The one scratch folder of the test suites (core, CLI, conformance, plugins,
// hosts; installed with the other fixtures for plugins outside the tree).
//
//   ScratchFolder dir("obj");          // /tmp/skinning_obj_XXXXXX, a new folder
//   io::writeObj(dir / "a.obj", mesh);  // dir.path() / "a.obj"
//   dir.write("b.obj", "v 0 0 0\n");    // bytes as given; returns the path
//                                       // ~ScratchFolder: removed with all it holds
//
// The name is unique (mkdtemp), so parallel test processes and several folders
// of one test never share one. The folder is readable by everyone (0755), for
// tests that run a tool as another user. The destructor first gives the owner
// access to every sub-folder again (tests make some unwritable), then removes
// the tree; it never throws.
#include <filesystem>
#include <string>
#include <string_view>

namespace skinning::test {

class ScratchFolder {
 public:
  // tag: a few letters naming the suite, part of the folder's name. Throws
  // std::runtime_error when the folder cannot be created.
  explicit ScratchFolder(std::string_view tag = "test");
  ~ScratchFolder();
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::filesystem::path& name) const { return path_ / name; }
  // Writes `content` (bytes, as is) to path()/name and returns that path;
  // throws std::runtime_error when the file cannot be written.
  std::filesystem::path write(const std::filesystem::path& name, std::string_view content) const;

 private:
  std::filesystem::path path_;
};

}  // namespace skinning::test
