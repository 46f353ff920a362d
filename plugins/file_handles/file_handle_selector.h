#pragma once
// Handle selector `file`: the reference handles of a dataset, read from a
// handles.dmat (#V x 1, bone index or -1 per vertex).
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

class FileHandleSelector : public HandleSelector {
 public:
  // path: handle file; empty means <character folder>/handles.dmat.
  explicit FileHandleSelector(std::string path = {}) : path_(std::move(path)) {}
  Eigen::VectorXi select(const Character& character) override;

  static HandleSelectorInfo info();

 private:
  std::string path_;
};

}  // namespace skinning::plugins
