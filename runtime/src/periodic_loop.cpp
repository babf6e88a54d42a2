#include "engram/runtime/periodic_loop.hpp"

namespace engram::rt {

bool parse_overrun_policy(std::string_view s, OverrunPolicy& out) noexcept {
  if (s == "skip") out = OverrunPolicy::Skip;
  else if (s == "catch-up") out = OverrunPolicy::CatchUp;
  else if (s == "stop") out = OverrunPolicy::Stop;
  else return false;
  return true;
}

bool parse_release(std::string_view s, Release& out) noexcept {
  if (s == "period") out = Release::Period;
  else if (s == "data") out = Release::Data;
  else return false;
  return true;
}

const char* to_string(OverrunPolicy p) noexcept {
  switch (p) {
    case OverrunPolicy::Skip: return "skip";
    case OverrunPolicy::CatchUp: return "catch-up";
    case OverrunPolicy::Stop: return "stop";
  }
  return "?";
}

}  // namespace engram::rt
