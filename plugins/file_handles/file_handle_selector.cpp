#include "file_handle_selector.h"

namespace skinning::plugins {

Eigen::VectorXi FileHandleSelector::select(const Character& character) {
  const std::filesystem::path path = path_.empty() ? character.handlesPath() : std::filesystem::path(path_);
  return loadHandles(path, character.mesh.vertexCount(), character.skeleton.boneCount());
}

HandleSelectorInfo FileHandleSelector::info() {
  HandleSelectorInfo info;
  info.name = "file";
  info.description = "Reference handles read from a handles.dmat file";
  info.parameters = {ParameterSpec::filePath("path", "",
                                             "Handle file (#V x 1 bone indices, -1 = none); "
                                             "empty: handles.dmat in the character's folder")};
  info.create = [](const ParameterSet& p) { return std::make_unique<FileHandleSelector>(p.text("path")); };
  return info;
}

}  // namespace skinning::plugins
