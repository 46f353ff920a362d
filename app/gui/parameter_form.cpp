#include "parameter_form.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>
#include <cmath>
#include <map>

#include "skinning/error.h"

namespace skinning::gui {
namespace {

double finiteOr(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

using FieldMaker = std::function<QWidget*(const ParameterSpec&, ParameterForm*, std::function<std::string()>&,
                                          std::function<void(const std::string&)>&)>;

const std::map<ParameterType, FieldMaker>& fieldMakers() {
  static const std::map<ParameterType, FieldMaker> makers = {
      {ParameterType::Number,
       [](const ParameterSpec& s, ParameterForm* form, auto& read, auto& write) -> QWidget* {
         auto* w = new QDoubleSpinBox;
         w->setDecimals(4);
         w->setRange(finiteOr(s.minimum, -1e9), finiteOr(s.maximum, 1e9));
         w->setSingleStep(0.1);
         w->setValue(std::get<double>(s.defaultValue));
         QObject::connect(w, &QDoubleSpinBox::valueChanged, form, &ParameterForm::edited);
         read = [w] { return QString::number(w->value(), 'g', 10).toStdString(); };
         write = [w](const std::string& t) { w->setValue(std::stod(t)); };
         return w;
       }},
      {ParameterType::Integer,
       [](const ParameterSpec& s, ParameterForm* form, auto& read, auto& write) -> QWidget* {
         auto* w = new QSpinBox;
         w->setRange(static_cast<int>(finiteOr(s.minimum, -1e9)), static_cast<int>(finiteOr(s.maximum, 1e9)));
         w->setValue(static_cast<int>(std::get<long long>(s.defaultValue)));
         QObject::connect(w, &QSpinBox::valueChanged, form, &ParameterForm::edited);
         read = [w] { return std::to_string(w->value()); };
         write = [w](const std::string& t) { w->setValue(std::stoi(t)); };
         return w;
       }},
      {ParameterType::Bool,
       [](const ParameterSpec& s, ParameterForm* form, auto& read, auto& write) -> QWidget* {
         auto* w = new QCheckBox;
         w->setChecked(std::get<bool>(s.defaultValue));
         QObject::connect(w, &QCheckBox::toggled, form, &ParameterForm::edited);
         read = [w] { return std::string(w->isChecked() ? "true" : "false"); };
         write = [w](const std::string& t) { w->setChecked(t == "true" || t == "1" || t == "on" || t == "yes"); };
         return w;
       }},
      {ParameterType::Choice,
       [](const ParameterSpec& s, ParameterForm* form, auto& read, auto& write) -> QWidget* {
         auto* w = new QComboBox;
         for (const auto& c : s.choices) w->addItem(QString::fromStdString(c));
         w->setCurrentText(QString::fromStdString(std::get<std::string>(s.defaultValue)));
         QObject::connect(w, &QComboBox::currentIndexChanged, form, &ParameterForm::edited);
         read = [w] { return w->currentText().toStdString(); };
         write = [w](const std::string& t) { w->setCurrentText(QString::fromStdString(t)); };
         return w;
       }},
      {ParameterType::FilePath,
       [](const ParameterSpec& s, ParameterForm* form, auto& read, auto& write) -> QWidget* {
         auto* w = new QLineEdit(QString::fromStdString(std::get<std::string>(s.defaultValue)));
         QObject::connect(w, &QLineEdit::editingFinished, form, &ParameterForm::edited);
         read = [w] { return w->text().toStdString(); };
         write = [w](const std::string& t) { w->setText(QString::fromStdString(t)); };
         return w;
       }},
  };
  return makers;
}

}  // namespace

ParameterForm::ParameterForm(QWidget* parent) : QWidget(parent), layout_(new QFormLayout(this)) {
  layout_->setContentsMargins(0, 0, 0, 0);
}

void ParameterForm::setSpecs(const std::vector<ParameterSpec>& specs) {
  while (layout_->rowCount() > 0) layout_->removeRow(0);
  fields_.clear();
  for (const auto& spec : specs) {
    Field field{spec, nullptr, {}, {}};
    field.widget = fieldMakers().at(spec.type)(spec, this, field.read, field.write);
    field.widget->setToolTip(QString::fromStdString(spec.help));
    auto* label = new QLabel(QString::fromStdString(spec.name));
    label->setToolTip(QString::fromStdString(spec.help));
    layout_->addRow(label, field.widget);
    fields_.push_back(std::move(field));
  }
}

std::vector<std::string> ParameterForm::assignments() const {
  std::vector<std::string> result;
  for (const auto& f : fields_) result.push_back(f.spec.name + "=" + f.read());
  return result;
}

void ParameterForm::setValue(const std::string& name, const std::string& text) {
  for (auto& f : fields_)
    if (f.spec.name == name) {
      ParameterSet check({f.spec});
      check.set(name, text);  // validates type and range
      f.write(text);
      return;
    }
  throw Error("unknown parameter '" + name + "'");
}

}  // namespace skinning::gui
