// A study's cases on disk: what each folder says of its case.
#include "sweep_cases.h"

#include <fstream>
#include <sstream>

namespace cdem::app::sweep {

bool finishedStatus(const std::string& s) { return s == "settled" || s == "end_time"; }

CaseFiles caseFiles(const fs::path& outDir, const io::StudyCase& c, bool analyse) {
  CaseFiles f;
  f.dir = fs::path("runs") / c.name;
  const fs::path d = outDir / f.dir;
  std::error_code ec;
  f.status = textField(readJson(d / "report.json"), "status", "");
  const bool analysed = !analyse || fs::exists(d / "analysis" / "analysis.json", ec);
  if (finishedStatus(f.status))
    f.state = analysed ? State::Done : State::Analyse;
  else if (f.status.rfind("stopped", 0) == 0)
    f.state = analysed || !fs::exists(d / "packing.toml", ec) ? State::Stopped : State::Analyse;
  else if (fs::exists(d / "checkpoint.bin", ec) &&
           (f.status.rfind("interrupted", 0) == 0 || (f.status.empty() && !fs::exists(d / "packing.toml", ec))))
    f.state = State::Restart;  // saved on a signal, or by --checkpoint-every before a kill
  else
    f.state = State::Fresh;
  return f;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

io::Json readJson(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return nullptr;
  // A file cut short (a run killed while it wrote) reads as none.
  io::Json j = io::Json::parse(readText(path.string()), nullptr, false);
  return j.is_discarded() ? io::Json() : j;
}

const io::Json* member(const io::Json& j, const std::string& key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

std::string textField(const io::Json& j, const std::string& key, const std::string& otherwise) {
  const io::Json* v = member(j, key);
  return v && v->is_string() ? v->get<std::string>() : otherwise;
}

double numberField(const io::Json& j, const std::string& key, double otherwise) {
  const io::Json* v = member(j, key);
  return v && v->is_number() ? v->get<double>() : otherwise;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

fs::path executable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("cdem") : exe;
}

}  // namespace cdem::app::sweep
