#pragma once
// Shared bits of engram-bench: argument parsing, JSON output, percentiles.
#include <fmt/core.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace engram::bench {

/// --key value pairs after the subcommand. Unknown keys are an error (exit 2).
class Args {
 public:
  Args(int argc, char** argv, int first, std::vector<std::string> known);
  bool has(const std::string& k) const { return v_.count(k) > 0; }
  std::string str(const std::string& k, const std::string& def) const;
  long long num(const std::string& k, long long def) const;
  double real(const std::string& k, double def) const;

 private:
  std::map<std::string, std::string> v_;
};

struct Summary {
  double p50 = 0, p99 = 0, p999 = 0, max = 0, mean = 0;
};
Summary summarize(std::vector<double> v);

/// Applies --fifo PRIO to the calling thread (warns if refused).
void apply_fifo(const Args& a);

/// A JSON object built field by field, printed on stdout.
class Json {
 public:
  Json& num(const std::string& k, double v) { return raw(k, fmt::format("{:.6g}", v)); }
  Json& integer(const std::string& k, long long v) { return raw(k, std::to_string(v)); }
  Json& str(const std::string& k, const std::string& v) { return raw(k, "\"" + v + "\""); }
  Json& raw(const std::string& k, const std::string& v) {
    body_ += (body_.empty() ? "" : ", ") + ("\"" + k + "\": " + v);
    return *this;
  }
  std::string text() const { return "{" + body_ + "}"; }
  void print() const { fmt::print("{}\n", text()); }

 private:
  std::string body_;
};

int bench_dds(const std::string& mode, const Args& a, const char* self);
int bench_loop(const Args& a);
int bench_spsc(const Args& a);
int bench_som(const Args& a);
int bench_plan(const Args& a);
int bench_constant_time(const Args& a);
int bench_render(const Args& a);
int bench_cycle(const Args& a);

}  // namespace engram::bench
