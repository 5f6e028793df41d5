#include "virial/core/log.hpp"

#include <cstdarg>
#include <cstdio>

#include "virial/core/communicator.hpp"

namespace virial {
namespace {
const Communicator* log_comm = nullptr;
bool is_root() { return log_comm == nullptr || log_comm->is_root(); }
}  // namespace

namespace log {
void set_communicator(const Communicator* comm) { log_comm = comm; }
void info(const std::string& line) {
  if (!is_root()) return;
  std::fputs(line.c_str(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}
void warning(const std::string& line) { info("warning: " + line); }
void error(const std::string& line) {
  std::fputs(line.c_str(), stderr);
  std::fputc('\n', stderr);
  std::fflush(stderr);
}
}  // namespace log

std::string format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list copy;
  va_copy(copy, args);
  int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::string out(static_cast<std::size_t>(n > 0 ? n : 0), '\0');
  std::vsnprintf(out.data(), out.size() + 1, fmt, args);
  va_end(args);
  return out;
}

}  // namespace virial
