#include "value_export.h"

#include "skinning/error.h"
#include "skinning/io/output_file.h"
#include "skinning/io/ply.h"

namespace skinning::gui {

namespace {

std::string describe(const ViewValues& v) {
  QString text = v.label;
  if (!v.coloring->referenceName.isEmpty()) text += " vs " + v.coloring->referenceName;
  return (text + " (" + v.coloring->valueUnit + ")").toStdString();
}

}  // namespace

void checkValuesPath(const std::filesystem::path& path) {
  const std::string extension = path.extension().string();
  if (extension != ".csv" && extension != ".ply")
    throw Error("--export-values " + path.string() + ": expected a .csv or .ply file");
  if (extension == ".csv") {
    io::checkWritableFile(path);
  } else {
    const std::filesystem::path dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
    io::checkWritableDirectory(dir);
    io::checkWritableFile(plyPathOfView(path, 0));
  }
}

std::filesystem::path plyPathOfView(const std::filesystem::path& path, int view) {
  std::filesystem::path out = path;
  out.replace_filename(path.stem().string() + "_view" + std::to_string(view + 1) + ".ply");
  return out;
}

std::vector<std::filesystem::path> writeViewValues(const std::filesystem::path& path, ColorMode mode,
                                                   const std::vector<ViewValues>& views, const Eigen::MatrixXi& F) {
  checkValuesPath(path);
  std::vector<int> with;
  for (int i = 0; i < static_cast<int>(views.size()); ++i)
    if (views[static_cast<std::size_t>(i)].coloring && views[static_cast<std::size_t>(i)].coloring->values.size())
      with.push_back(i);
  if (with.empty())
    throw Error("no per-vertex values to export: the " + colorModeName(mode).toStdString() +
                " mode shows none, or no view has a result");
  const std::string modeLine = "color mode: " + colorModeName(mode).toStdString();
  std::vector<std::filesystem::path> written;
  if (path.extension() == ".csv") {
    std::vector<io::VertexColumn> columns;
    for (const int i : with)
      columns.push_back(
          {describe(views[static_cast<std::size_t>(i)]), views[static_cast<std::size_t>(i)].coloring->values});
    io::writeVertexCsv(
        path, columns,
        {modeLine, "values: " + views[static_cast<std::size_t>(with.front())].coloring->valueName.toStdString() +
                       ", exactly what the colors show (before the color ramp)"});
    written.push_back(path);
    return written;
  }
  const std::filesystem::path dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  io::OutputFolder out(dir, path.stem().string() + "_view", ".ply");
  for (const int i : with) {
    const ViewValues& v = views[static_cast<std::size_t>(i)];
    if (!v.V || v.V->rows() != v.coloring->values.size())
      throw Error("view " + std::to_string(i + 1) + " has no deformed mesh to export");
    const std::filesystem::path file = plyPathOfView(path, i);
    out.write(file.filename().string(), [&](std::ostream& stream) {
      io::writePly(stream, *v.V, F, {{v.coloring->valueName.toStdString(), v.coloring->values}},
                   {modeLine, describe(v)});
    });
    written.push_back(file);
  }
  out.commit();
  return written;
}

}  // namespace skinning::gui
