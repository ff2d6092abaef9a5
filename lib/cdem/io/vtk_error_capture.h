#pragma once
// Internal to cdem_io (includes VTK). VTK reports failures through error events that it
// otherwise prints to the terminal; this collects them so that they can be put into the
// cdem::Error that is thrown instead.
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkNew.h>
#include <vtkObject.h>

#include <string>

namespace cdem::io::detail {

class VtkErrorCapture {
 public:
  VtkErrorCapture() {
    callback_->SetClientData(&messages_);
    callback_->SetCallback(&VtkErrorCapture::record);
  }
  VtkErrorCapture(const VtkErrorCapture&) = delete;
  VtkErrorCapture& operator=(const VtkErrorCapture&) = delete;

  /// Routes `object`'s error and warning events here (and off the terminal).
  void watch(vtkObject* object) {
    object->AddObserver(vtkCommand::ErrorEvent, callback_);
    object->AddObserver(vtkCommand::WarningEvent, callback_);
  }
  vtkCommand* command() { return callback_; }
  bool any() const { return !messages_.empty(); }
  const std::string& messages() const { return messages_; }

 private:
  static void record(vtkObject*, unsigned long, void* clientData, void* callData) {
    auto* out = static_cast<std::string*>(clientData);
    const char* text = static_cast<const char*>(callData);
    std::string line = text ? text : "unknown VTK error";
    while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
    if (!out->empty()) *out += "; ";
    *out += line;
  }

  std::string messages_;
  vtkNew<vtkCallbackCommand> callback_;
};

}  // namespace cdem::io::detail
