// MainWindow: pictures (renderAt, grabWindow, renderFrames), experiment files
// (currentSettings, save and open), and the Export menu: PNG, GIF, MP4, OBJ
// frames and glTF of view 1, written through core's frame_export.h as the CLI
// writes them.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QInputDialog>
#include <QLineEdit>
#include <QPainter>
#include <QPushButton>
#include <QSpinBox>
#include <algorithm>

#include "gif_writer.h"
#include "image_output.h"
#include "main_window_parts.h"
#include "skinning/error.h"
#include "skinning/frame_export.h"
#include "skinning/io/output_file.h"
#include "value_export.h"

namespace skinning::gui {

QImage MainWindow::renderAt(double t, const QSize& size) {
  time_ = std::clamp(t, 0.0, duration());
  syncTimeSlider();
  rendering_ = true;  // a picture: the still-frame checks run even during playback
  refreshFrame();
  rendering_ = false;
  QApplication::processEvents();
  const int n = overlayCheck_->isChecked() ? 1 : viewCount();
  // 1-3 views side by side, 4 in a 2 x 2 grid (as on screen).
  const int columns = n <= 3 ? n : 2, rows = n <= 3 ? 1 : 2;
  std::vector<QImage> images;
  for (int i = 0; i < n; ++i) {
    MeshView* view = views_[static_cast<std::size_t>(i)];
    if (size.isValid()) {
      const int w = size.width() / columns + (i % columns == columns - 1 ? size.width() % columns : 0);
      const int h = size.height() / rows + (i / columns == rows - 1 ? size.height() % rows : 0);
      images.push_back(view->render(QSize(w, h)));
    } else {
      images.push_back(view->grabPicture());
    }
  }
  if (n == 1) return images.front();
  int width = 0, height = 0;
  for (int i = 0; i < columns; ++i) width += images[static_cast<std::size_t>(i)].width();
  for (int r = 0; r < rows; ++r) height += images[static_cast<std::size_t>(r * columns)].height();
  QImage all(width, height, QImage::Format_RGB32);
  all.fill(Qt::white);
  QPainter painter(&all);
  int y = 0;
  for (int r = 0; r < rows; ++r) {
    int x = 0;
    for (int col = 0; col < columns; ++col) {
      const int i = r * columns + col;
      if (i >= n) break;
      painter.drawImage(x, y, images[static_cast<std::size_t>(i)]);
      x += images[static_cast<std::size_t>(i)].width();
    }
    y += images[static_cast<std::size_t>(r * columns)].height();
  }
  return all;
}

QImage MainWindow::grabWindow() {
  QApplication::processEvents();
  // QWidget::grab() leaves out what the views paint over OpenGL: draw their framebuffers over it.
  QImage image = grab().toImage();
  QPainter painter(&image);
  for (MeshView* view : views_)
    if (view->isVisible())
      painter.drawImage(QRectF(view->mapTo(this, QPoint(0, 0)), view->size()), view->grabPicture());
  painter.end();
  return image;
}

std::vector<QImage> MainWindow::renderFrames(int frames, const QSize& size) {
  std::vector<QImage> images;
  const double D = duration();
  for (int i = 0; i < frames; ++i) {
    images.push_back(renderAt(D * i / std::max(1, frames - 1), size));
    if (frameFailed()) throw Error("rendering frame " + std::to_string(i) + " failed: " + lastError().toStdString());
  }
  return images;
}

ViewerSettings MainWindow::currentSettings() const {
  ViewerSettings s;
  s.dataset = settings_.dataset;
  s.animation = settings_.animation;
  s.views.clear();
  for (int i = 0; i < viewCount(); ++i) s.views.push_back(viewSpec(i));
  s.colorMode = colorCombo_->currentText();
  s.bone = boneSpin_->value();
  s.reference = referenceCombo_->currentText();
  s.fixedRange = fixedRangeCheck_->isChecked();
  s.rangeLo = rangeLoSpin_->value();
  s.rangeHi = rangeHiSpin_->value();
  s.overlay = overlayCheck_->isChecked();
  const QString source = poseCombo_->currentData().toString();
  s.poseSource = source.startsWith("example:") ? "example" : source;
  s.example = source.startsWith("example:") ? source.mid(8).toInt() : 0;
  s.duration = duration();
  s.time = time_;
  s.poseFile = poseFileAnimation_ ? poseFilePath_ : QString();
  s.boneRotations = boneRotations_;
  s.keys = keys_.keys();
  s.gizmo = gizmoCombo_->currentText();
  s.showSkeleton = skeletonCheck_->isChecked();
  s.skeletonStyle = skeletonStyleCombo_->currentText();
  for (int i = 0; i < viewCount(); ++i)
    s.viewSkeletonStyles.push_back(viewControls_[static_cast<std::size_t>(i)]->skeleton->currentText());
  s.checkerScale = checkerSpin_->value();
  s.boneLabels = boneLabelsCombo_->currentText();
  s.showMesh = meshCheck_->isChecked();
  s.render = {wireframeCheck_->isChecked(), flatCheck_->isChecked(), onTopCheck_->isChecked()};
  s.slice = sliceSettings();
  s.camera = camera_.state();
  s.staticMesh = settings_.staticMesh;
  s.truthMesh = settings_.truthMesh;
  for (TimelineMetric m : metricsPanel_->chosenMetrics()) s.metrics << timelineMetricInfo(m).key;
  s.metricsSamples = metricsSamples_;
  s.truthSequence = settings_.truthSequence;
  s.viewReferences.clear();
  for (int i = 0; i < viewCount(); ++i)
    s.viewReferences.push_back(viewControls_[static_cast<std::size_t>(i)]->reference->currentData().toString());
  return s;
}

std::vector<std::filesystem::path> MainWindow::exportValues(const QString& path) const {
  if (!pipeline_) throw Error("nothing to export: the methods are not set up");
  const Registry& r = plugins_.registry();
  std::vector<ViewValues> views;
  for (int i = 0; i < viewCount(); ++i) {
    const ViewSpec spec = viewSpec(i);
    const QString label = QString("view %1: %2 (handles %3, weights %4)")
                              .arg(i + 1)
                              .arg(methodLabel(r, "deformer", spec.deformer), methodLabel(r, "handles", spec.handles),
                                   methodLabel(r, "solver", spec.solver));
    views.push_back({label, &colorings_[static_cast<std::size_t>(i)], &frameV_[static_cast<std::size_t>(i)]});
  }
  const ColorMode mode = parseColorMode(colorCombo_->currentText()).value_or(ColorMode::Shading);
  return writeViewValues(path.toStdString(), mode, views, character_->mesh.F);
}

void MainWindow::exportValuesAs(const QString& format) {
  try {
    const QString file = QFileDialog::getSaveFileName(this, "Export the per-vertex values of the color mode",
                                                      "values." + format, format.toUpper() + " (*." + format + ")");
    if (file.isEmpty()) return;
    for (const auto& written : exportValues(file)) appendLog("wrote " + QString::fromStdString(written.string()));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::saveExperiment(const QString& path) const {
  io::writeFileAtomically(path.toStdString(), experimentJson(currentSettings()));
}

void MainWindow::openExperiment() {
  const QString file = QFileDialog::getOpenFileName(this, "Open an experiment", QString(), "Experiments (*.json)");
  if (file.isEmpty()) return;
  try {
    ViewerSettings loaded = readExperiment(file);
    if (loaded.dataset.isEmpty()) loaded.dataset = settings_.dataset;
    settings_ = loaded;
    configurationError_.clear();
    populateMethods();
    applyMetricsSettings();
    time_ = settings_.time;
    loadDataset(settings_.dataset);
    appendLog("opened experiment " + file);
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::saveExperimentAs() {
  const QString file =
      QFileDialog::getSaveFileName(this, "Save the experiment", "experiment.json", "Experiments (*.json)");
  if (file.isEmpty()) return;
  try {
    saveExperiment(file);
    appendLog("saved experiment " + file);
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

namespace {

// "WIDTHxHEIGHT" from the user, default `current`; an invalid size when cancelled.
QSize askSize(QWidget* parent, const QSize& current) {
  bool ok = false;
  const QString text = QInputDialog::getText(parent, "Image size", "width x height in pixels:", QLineEdit::Normal,
                                             QString("%1x%2").arg(current.width()).arg(current.height()), &ok);
  if (!ok) return {};
  const QStringList parts = text.toLower().split('x');
  const int w = parts.size() == 2 ? parts[0].trimmed().toInt() : 0,
            h = parts.size() == 2 ? parts[1].trimmed().toInt() : 0;
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    throw Error("image size '" + text.toStdString() + "': expected WxH, 16 to 8192 a side");
  return {w, h};
}

}  // namespace

void MainWindow::exportScreenshot() {
  try {
    const QString file = QFileDialog::getSaveFileName(this, "Save a screenshot", "screenshot.png", "PNG (*.png)");
    if (file.isEmpty()) return;
    const QSize size = askSize(this, views_[0]->size() * (overlayCheck_->isChecked() ? 1 : std::min(2, viewCount())));
    if (!size.isValid()) return;
    const QImage image = renderAt(time_, size);
    writePng(image, file.toStdString());
    appendLog(QString("wrote %1 (%2x%3)").arg(file).arg(image.width()).arg(image.height()));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::exportAnimation(const QString& format) {
  try {
    const QString file = QFileDialog::getSaveFileName(this, "Save the animation", "animation." + format,
                                                      format.toUpper() + " (*." + format + ")");
    if (file.isEmpty()) return;
    bool ok = false;
    const int frames = QInputDialog::getInt(this, "Frames", "frames over the duration:", 48, 2, 10000, 1, &ok);
    if (!ok) return;
    const QSize size = askSize(this, QSize(640, 400) * 1);
    if (!size.isValid()) return;
    playButton_->setChecked(false);
    const std::vector<QImage> images = renderFrames(frames, size);
    const double fps = frames / duration();  // N frames play the duration
    if (format == "mp4") {
      writeMp4(images, fps, file.toStdString());
    } else {
      GifWriter gif(file, images.front().width() / 2 * 2, images.front().height() / 2 * 2, duration(), frames);
      for (const QImage& image : images) gif.add(image);
      gif.close();
    }
    appendLog(QString("wrote %1 (%2 frames over %3 s)").arg(file).arg(frames).arg(duration()));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::exportObjFrames() {
  try {
    if (!pipeline_ || pipeline_->views.empty()) throw Error("nothing to export: the methods are not set up");
    const QString dir = QFileDialog::getExistingDirectory(this, "Folder for the OBJ frames of view 1");
    if (dir.isEmpty()) return;
    bool ok = false;
    const int frames = QInputDialog::getInt(this, "Frames", "frames over the duration:", 30, 1, 100000, 1, &ok);
    if (!ok) return;
    Session& s = *pipeline_->views[0]->session;
    std::vector<PoseParameters> poses;
    for (int i = 0; i < frames; ++i) poses.push_back(poseAt(frames > 1 ? duration() * i / (frames - 1) : time_));
    writeObjFrames(s, dir.toStdString(), poses);  // the same files as `skinning deform --out-dir`
    appendLog(QString("wrote %1 OBJ frames of view 1 to %2").arg(frames).arg(dir));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

void MainWindow::exportGltf() {
  try {
    if (!pipeline_ || pipeline_->views.empty()) throw Error("nothing to export: the methods are not set up");
    const QString file =
        QFileDialog::getSaveFileName(this, "Export view 1 as glTF", "animation.glb", "glTF (*.glb *.gltf)");
    if (file.isEmpty()) return;
    writerFor(plugins_.registry(), file.toStdString());  // an unknown extension fails before any work
    Session& s = *pipeline_->views[0]->session;
    // A rig plays the animation only: posed bones on top of it are baked.
    const bool skinned =
        s.deformerInfo()->capabilities.exportsAsSkinnedRig &&
        std::all_of(boneRotations_.begin(), boneRotations_.end(), [](const auto& r) { return r.isIdentity(); });
    // What plays is the character's own clip (not a pose file, a stress test or the rest pose): keep its keys.
    const bool playsTheCharactersClip =
        poseCombo_->currentData().toString() == "animation" && !poseFileAnimation_ && character_->animation;
    const int frames = 60;
    std::vector<double> times;
    std::vector<PoseParameters> poses;
    for (int i = 0; i < frames; ++i) {
      times.push_back(duration() * i / (frames - 1));
      poses.push_back(poseAt(times.back()));
    }
    // The same routine as `skinning export`.
    const CharacterExport what =
        animationExport(s, std::move(times), std::move(poses), skinned, playsTheCharactersClip);
    writeCharacterFile(plugins_.registry(), file.toStdString(), what);
    appendLog(QString("wrote %1: %2 %3")
                  .arg(file)
                  .arg(what.clips.empty() ? QString("%1 frames").arg(frames) : QString("the file's clips, keys kept"))
                  .arg(skinned ? "as a skinned rig" : "as morph targets"));
  } catch (...) {
    appendLog("error: " + QString::fromStdString(currentExceptionMessage()));
  }
}

}  // namespace skinning::gui
