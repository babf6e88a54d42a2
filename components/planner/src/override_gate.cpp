#include "engram/planner/override_gate.hpp"

namespace engram::planner {

bool OverrideGate::on_time(const WriterId& writer, std::int64_t stamp_ns, std::int64_t now_ns) noexcept {
  const std::int64_t lag = now_ns - stamp_ns;
  Entry* oldest = &table_[0];
  Entry* e = nullptr;
  for (Entry& t : table_) {
    if (t.used > 0 && t.writer == writer) {
      e = &t;
      break;
    }
    if (t.used < oldest->used) oldest = &t;
  }
  if (!e) {
    e = oldest;
    *e = Entry{writer, lag, 0};
  }
  e->used = ++clock_;
  if (lag < e->quickest) e->quickest = lag;
  return lag - e->quickest <= max_delay_ns_;
}

}  // namespace engram::planner
