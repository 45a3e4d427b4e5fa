// CSV export: one file per topic, a header row of field names, one row per sample.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "recording_tools.h"
#include "tool_support.h"

namespace foresight::rec {

namespace fs = std::filesystem;

namespace {

// Collects field names (first sample) and values as CSV text.
class CsvSink : public FieldSink {
 public:
  bool header_done = false;
  std::string header, row;
  void number(const char* n, double v) override {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    add(n, b);
  }
  void integer(const char* n, int64_t v) override { add(n, std::to_string(v)); }
  void unsigned_integer(const char* n, uint64_t v) override { add(n, std::to_string(v)); }
  void text(const char* n, const char* v) override {
    std::string q = "\"";
    for (const char* c = v; *c; ++c) q += (*c == '"') ? std::string("\"\"") : std::string(1, *c);
    add(n, q + "\"");
  }

 private:
  void add(const char* n, const std::string& v) {
    if (!header_done) header += std::string(",") + n;
    row += "," + v;
  }
};

}  // namespace

std::vector<std::string> export_csv(const Recording& r, const std::string& dir) {
  fs::create_directories(dir);
  Decoders dec(r);
  std::map<uint16_t, std::pair<std::unique_ptr<std::ofstream>, CsvSink>> files;
  std::vector<std::string> written;
  for (const auto& m : r.messages) {
    Sample* s = dec.decode(m);
    if (!s) continue;
    const TopicInfo* t = dec.topic(m.channel_id);
    auto& [out, sink] = files[m.channel_id];
    if (!out) {
      const fs::path p = fs::path(dir) / (std::string(t->short_name) + ".csv");
      out = std::make_unique<std::ofstream>(p);
      if (!*out) throw std::runtime_error(p.string() + ": cannot be written");
      written.push_back(p.string());
    }
    sink.row = std::to_string(m.log_time_ns);
    t->fields(s->get(), sink);
    if (!sink.header_done) {
      *out << "log_time_ns" << sink.header << "\n";
      sink.header_done = true;
    }
    *out << sink.row << "\n";
  }
  for (auto& [ch, f] : files) {
    f.first->flush();
    if (!*f.first) throw std::runtime_error(dir + ": write failed");
  }
  return written;
}

}  // namespace foresight::rec
