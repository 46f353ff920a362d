#pragma once
// A form with one widget per declared plugin parameter (ParameterSpec): spin
// boxes for numbers and integers, a check box for bools, a combo box for
// choices, a line edit for paths. The widget for each type comes from a table,
// so a new parameter type is one entry.
#include <QWidget>
#include <functional>
#include <vector>

#include "skinning/plugin/parameters.h"

class QFormLayout;

namespace skinning::gui {

class ParameterForm : public QWidget {
  Q_OBJECT
 public:
  explicit ParameterForm(QWidget* parent = nullptr);
  // Replaces the widgets with those of `specs`, at their defaults.
  void setSpecs(const std::vector<ParameterSpec>& specs);
  // Current values as "key=value" strings (for MethodChoice).
  std::vector<std::string> assignments() const;
  // Sets one value from text (e.g. from the command line); throws Error if unknown.
  void setValue(const std::string& name, const std::string& text);

 signals:
  void edited();

 private:
  struct Field {
    ParameterSpec spec;
    QWidget* widget;
    std::function<std::string()> read;
    std::function<void(const std::string&)> write;
  };
  QFormLayout* layout_;
  std::vector<Field> fields_;
};

}  // namespace skinning::gui
